// MeshSet helpers and mesh_stats(): watertightness, Euler characteristic and area, the properties the
// tests assert and the CLI reports.
#include <algorithm>

#include <glm/geometric.hpp>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "sonovox/mesh/surface_mesh.h"
#include "sonovox/volume/tissue_table.h"

namespace sonovox {

size_t MeshSet::triangle_count() const {
  size_t n = 0;
  for (const auto& l : layers) n += l.triangle_count();
  return n;
}

size_t MeshSet::vertex_count() const {
  size_t n = 0;
  for (const auto& l : layers) n += l.vertex_count();
  return n;
}

const SurfaceMesh* MeshSet::find(uint8_t label) const {
  for (const auto& l : layers) {
    if (l.label == label) return &l;
  }
  return nullptr;
}

std::array<bool, 256> LayerSelection::wanted() const {
  std::array<bool, 256> w{};
  if (labels.empty()) {
    w.fill(true);
  } else {
    for (uint8_t g : labels) w[g] = true;
  }
  w[0] = false;  // air is never a tissue layer
  return w;
}

void name_layers(MeshSet& set, const TissueTable& tissues) {
  for (auto& l : set.layers) {
    if (l.label == kSkinLayer) {
      l.name = "skin";
      l.color_rgb = {224, 172, 150};
      continue;
    }
    const TissueProperties* t = tissues.find(l.label);
    l.name = t ? t->name : "label " + std::to_string(l.label);
    l.color_rgb = t ? t->color_rgb : std::array<uint8_t, 3>{200, 200, 200};
  }
}

MeshStats mesh_stats(const SurfaceMesh& mesh) {
  MeshStats s;
  const size_t nt = mesh.triangle_count();
  s.triangles = nt;
  std::vector<uint64_t> directed(nt * 3), undirected(nt * 3);
  std::vector<uint8_t> used(mesh.vertex_count(), 0);
  for (size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint64_t a = mesh.indices[t * 3 + size_t(k)], b = mesh.indices[t * 3 + size_t((k + 1) % 3)];
      directed[t * 3 + size_t(k)] = (a << 32) | b;
      undirected[t * 3 + size_t(k)] = (std::min(a, b) << 32) | std::max(a, b);
      used[a] = 1;
    }
  }
  s.vertices = uint64_t(std::count(used.begin(), used.end(), uint8_t(1)));
  tbb::parallel_sort(directed.begin(), directed.end());
  tbb::parallel_sort(undirected.begin(), undirected.end());
  for (size_t i = 1; i < directed.size(); ++i) s.misoriented_edges += directed[i] == directed[i - 1];
  for (size_t i = 0; i < undirected.size();) {
    size_t j = i;
    while (j < undirected.size() && undirected[j] == undirected[i]) ++j;
    ++s.edges;
    if (j - i == 1) ++s.boundary_edges;
    if (j - i >= 3) ++s.nonmanifold_edges;
    i = j;
  }
  s.watertight = nt > 0 && s.boundary_edges == 0 && s.nonmanifold_edges == 0 && s.misoriented_edges == 0;
  s.euler_characteristic = int64_t(s.vertices) - int64_t(s.edges) + int64_t(nt);
  s.area_mm2 = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, nt), 0.0,
      [&](const tbb::blocked_range<size_t>& r, double acc) {
        for (size_t t = r.begin(); t != r.end(); ++t) {
          const glm::dvec3 a(mesh.positions_mm[mesh.indices[t * 3]]), b(mesh.positions_mm[mesh.indices[t * 3 + 1]]),
              c(mesh.positions_mm[mesh.indices[t * 3 + 2]]);
          acc += 0.5 * glm::length(glm::cross(b - a, c - a));
        }
        return acc;
      },
      std::plus<double>());
  return s;
}

MeshStats mesh_stats(const MeshSet& set) {
  MeshStats s;
  s.watertight = !set.layers.empty();
  for (const auto& l : set.layers) {
    const MeshStats m = mesh_stats(l);
    s.triangles += m.triangles;
    s.vertices += m.vertices;
    s.edges += m.edges;
    s.boundary_edges += m.boundary_edges;
    s.nonmanifold_edges += m.nonmanifold_edges;
    s.misoriented_edges += m.misoriented_edges;
    s.watertight = s.watertight && m.watertight;
    s.euler_characteristic += m.euler_characteristic;
    s.area_mm2 += m.area_mm2;
  }
  return s;
}

}  // namespace sonovox
