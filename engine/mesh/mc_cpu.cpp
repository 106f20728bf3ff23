// Marching cubes on the CPU: the reference the compute shaders (shaders/mc_*.comp) are tested against.
// Per cube block: count (vertices, triangles), a prefix sum over blocks, then emit; a triangle's
// vertex owned by another block is found by binary search among that block's sorted slot keys.
#include <algorithm>
#include <atomic>
#include <bit>

#include <glm/geometric.hpp>
#include <tbb/parallel_for.h>

#include "mesh/mesh_internal.h"
#include "sonovox/mesh/marching_cubes.h"

namespace sonovox::mesh_internal {

namespace {

struct Corners {
  uint8_t c[8];
};
Corners cube_corners(const BrickSet& b, uint32_t block, int x, int y, int z) {
  Corners k;
  for (int i = 0; i < 8; ++i) k.c[i] = brick_label(b, block, x + (i & 1), y + ((i >> 1) & 1), z + ((i >> 2) & 1));
  return k;
}

// Bit 0: side 0 has a vertex, bit 1: side 1 (see slot_key).
int edge_sides(uint8_t l0, uint8_t l1, const McMode& mode) {
  if (l0 == l1) return 0;
  if (mode.skin) return (l0 == 0) != (l1 == 0) ? 1 : 0;
  return int(l0 != 0 && mode.wanted[l0]) | (int(l1 != 0 && mode.wanted[l1]) << 1);
}

bool inside(uint8_t label, uint8_t layer, bool skin) { return skin ? label != 0 : label == layer; }

// Calls f(layer, case) for every surface through the cube.
template <class F>
void for_each_surface(const Corners& k, const McMode& mode, F&& f) {
  if (mode.skin) {
    int m = 0;
    for (int i = 0; i < 8; ++i) m |= int(k.c[i] != 0) << i;
    if (m != 0 && m != 255) f(uint8_t(kSkinLayer), m);
    return;
  }
  for (int i = 0; i < 8; ++i) {
    const uint8_t l = k.c[i];
    if (l == 0 || !mode.wanted[l]) continue;
    bool seen = false;
    for (int j = 0; j < i; ++j) seen |= k.c[j] == l;
    if (seen) continue;
    int m = 0;
    for (int j = 0; j < 8; ++j) m |= int(k.c[j] == l) << j;
    if (m != 255) f(l, m);
  }
}

glm::dvec3 membership_gradient(const BrickSet& b, uint32_t block, glm::ivec3 p, uint8_t layer, bool skin) {
  auto m = [&](int dx, int dy, int dz) {
    return double(inside(brick_label(b, block, p.x + dx, p.y + dy, p.z + dz), layer, skin));
  };
  return {m(1, 0, 0) - m(-1, 0, 0), m(0, 1, 0) - m(0, -1, 0), m(0, 0, 1) - m(0, 0, -1)};
}

// Members of `layer` among the 27 voxels around p: the box-filtered membership (x 27) whose 1/2 level
// places the vertex along its edge (binary membership alone would put every vertex at the edge's middle
// and overestimate curved areas by several percent).
int smoothed_membership(const BrickSet& b, uint32_t block, glm::ivec3 p, uint8_t layer, bool skin) {
  int n = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) n += inside(brick_label(b, block, p.x + dx, p.y + dy, p.z + dz), layer, skin);
  return n;
}

}  // namespace

double edge_crossing(int n0, int n1) {
  if (n0 == n1) return 0.5;
  return std::clamp((13.5 - double(n0)) / double(n1 - n0), kMinCrossing, 1.0 - kMinCrossing);
}

uint8_t brick_label(const BrickSet& bricks, uint32_t block, int x, int y, int z) {
  const int dx = x < 0 ? -1 : (x >= 8 ? 1 : 0), dy = y < 0 ? -1 : (y >= 8 ? 1 : 0), dz = z < 0 ? -1 : (z >= 8 ? 1 : 0);
  const uint32_t e = bricks.neighbors[block * 27 + uint32_t((dx + 1) + 3 * (dy + 1) + 9 * (dz + 1))];
  if (e & kUniformBit) return uint8_t(e & 0xffu);
  const uint32_t off = uint32_t(((x & 7) << 6) | ((y & 7) << 3) | (z & 7));
  return uint8_t((bricks.leaf_labels[e * 128 + off / 4] >> ((off & 3) * 8)) & 0xffu);
}

McMode make_mode(const LayerSelection& selection) {
  McMode mode;
  mode.skin = selection.skin;
  mode.wanted = selection.wanted();
  return mode;
}

McCounts count_block(const BrickSet& bricks, uint32_t block, const McMode& mode) {
  const CaseTable& table = case_table();
  McCounts n;
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        const Corners k = cube_corners(bricks, block, x, y, z);
        for (int a = 0; a < 3; ++a) n.vertices += uint32_t(std::popcount(unsigned(edge_sides(k.c[0], k.c[1 << a], mode))));
        for_each_surface(k, mode, [&](uint8_t, int m) { n.triangles += table.triangle_count[m]; });
      }
  return n;
}

void emit_block(const BrickSet& bricks, uint32_t block, const McMode& mode, std::vector<McVertex>& vertices,
                std::vector<McTriangle>& triangles) {
  const CaseTable& table = case_table();
  const glm::ivec3 base = bricks.blocks[block] * 8;
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        const Corners k = cube_corners(bricks, block, x, y, z);
        for (int a = 0; a < 3; ++a) {
          const uint8_t l[2] = {k.c[0], k.c[1 << a]};
          const int sides = edge_sides(l[0], l[1], mode);
          const glm::ivec3 p(x, y, z), unit(a == 0, a == 1, a == 2);
          for (int side = 0; side < 2; ++side) {
            if (!((sides >> side) & 1)) continue;
            const uint8_t layer = mode.skin ? uint8_t(kSkinLayer) : l[side];
            glm::dvec3 n = -(membership_gradient(bricks, block, p, layer, mode.skin) +
                             membership_gradient(bricks, block, p + unit, layer, mode.skin));
            const double len = glm::length(n);
            if (len > 1e-12) {
              n /= len;
            } else {  // flat gradient: from the inside end towards the outside one
              n = glm::dvec3(unit) * (inside(l[0], layer, mode.skin) ? 1.0 : -1.0);
            }
            const double t = edge_crossing(smoothed_membership(bricks, block, p, layer, mode.skin),
                                           smoothed_membership(bricks, block, p + unit, layer, mode.skin));
            const glm::dvec3 ijk = glm::dvec3(base + p) + t * glm::dvec3(unit);
            vertices.push_back({slot_key(x, y, z, a, side), layer,
                                glm::vec3(bricks.origin_mm + bricks.voxel_mm * ijk), glm::vec3(n)});
          }
        }
        for_each_surface(k, mode, [&](uint8_t layer, int m) {
          for (int t = 0; t < table.triangle_count[m]; ++t) {
            McTriangle tri;
            tri.layer = layer;
            for (int v = 0; v < 3; ++v) {
              const int e = table.edges[m][t * 3 + v];
              const glm::ivec3 o = glm::ivec3(x, y, z) + edge_origin(e);
              const int nb = int(o.x >= 8) | (int(o.y >= 8) << 1) | (int(o.z >= 8) << 2);
              const int side = mode.skin ? 0 : (k.c[edge_corner(e, 0)] == layer ? 0 : 1);
              tri.owner_block[v] = bricks.owner_blocks[block * 8 + uint32_t(nb)];
              tri.key[v] = slot_key(o.x & 7, o.y & 7, o.z & 7, edge_axis(e), side);
            }
            triangles.push_back(tri);
          }
        });
      }
}

MeshSet split_layers(const std::vector<uint8_t>& vertex_layer, std::vector<glm::vec3>&& positions,
                     std::vector<glm::vec3>&& normals, std::vector<uint32_t>&& indices, double voxel_mm) {
  MeshSet set;
  set.voxel_mm = voxel_mm;
  std::array<int, 256> slot;
  slot.fill(-1);
  std::array<uint64_t, 256> vcount{}, tcount{};
  for (uint8_t l : vertex_layer) ++vcount[l];
  for (size_t t = 0; t < indices.size(); t += 3) ++tcount[vertex_layer[indices[t]]];
  int used = 0;
  for (int l = 0; l < 256; ++l) used += vcount[l] > 0;
  if (used == 1) {  // one layer: no copy
    SurfaceMesh m;
    m.label = vertex_layer.empty() ? kSkinLayer : vertex_layer[0];
    m.positions_mm = std::move(positions);
    m.normals = std::move(normals);
    m.indices = std::move(indices);
    set.layers.push_back(std::move(m));
    return set;
  }
  for (int l = 0; l < 256; ++l) {
    if (!vcount[l]) continue;
    slot[l] = int(set.layers.size());
    SurfaceMesh m;
    m.label = uint8_t(l);
    m.positions_mm.reserve(vcount[l]);
    m.normals.reserve(vcount[l]);
    m.indices.reserve(tcount[l] * 3);
    set.layers.push_back(std::move(m));
  }
  std::vector<uint32_t> remap(vertex_layer.size());
  for (size_t v = 0; v < vertex_layer.size(); ++v) {
    SurfaceMesh& m = set.layers[size_t(slot[vertex_layer[v]])];
    remap[v] = uint32_t(m.positions_mm.size());
    m.positions_mm.push_back(positions[v]);
    m.normals.push_back(normals[v]);
  }
  for (size_t t = 0; t < indices.size(); ++t) {
    set.layers[size_t(slot[vertex_layer[indices[t - t % 3]]])].indices.push_back(remap[indices[t]]);
  }
  return set;
}

}  // namespace sonovox::mesh_internal

namespace sonovox {

Result<MeshSet> marching_cubes_cpu(const LabelVolume& volume, const MarchingCubesDesc& desc) {
  using namespace mesh_internal;
  const McMode mode = make_mode(desc.selection);
  const BrickSet bricks = build_bricks(volume, mode.skin);
  const uint32_t n = uint32_t(bricks.blocks.size());
  std::vector<McCounts> counts(n);
  tbb::parallel_for(uint32_t(0), n, [&](uint32_t b) { counts[b] = count_block(bricks, b, mode); });
  std::vector<uint64_t> vbase(n + 1, 0), tbase(n + 1, 0);
  for (uint32_t b = 0; b < n; ++b) {
    vbase[b + 1] = vbase[b] + counts[b].vertices;
    tbase[b + 1] = tbase[b] + counts[b].triangles;
  }
  if (vbase[n] >= UINT32_MAX) return fail(ErrorCode::OutOfMemory, "marching cubes: ", vbase[n], " vertices exceed 32-bit indices");
  std::vector<uint32_t> keys(vbase[n]);
  std::vector<uint8_t> layer(vbase[n]);
  std::vector<glm::vec3> positions(vbase[n]), normals(vbase[n]);
  std::vector<uint32_t> indices(tbase[n] * 3);
  tbb::parallel_for(uint32_t(0), n, [&](uint32_t b) {
    std::vector<McVertex> vs;
    std::vector<McTriangle> ts;
    emit_block(bricks, b, mode, vs, ts);
    for (size_t i = 0; i < vs.size(); ++i) {
      keys[vbase[b] + i] = vs[i].key;
      layer[vbase[b] + i] = vs[i].layer;
      positions[vbase[b] + i] = vs[i].position_mm;
      normals[vbase[b] + i] = vs[i].normal;
    }
  });
  std::atomic<bool> broken{false};
  tbb::parallel_for(uint32_t(0), n, [&](uint32_t b) {
    std::vector<McVertex> vs;
    std::vector<McTriangle> ts;
    emit_block(bricks, b, mode, vs, ts);
    for (size_t t = 0; t < ts.size(); ++t) {
      for (int v = 0; v < 3; ++v) {
        const uint32_t ob = ts[t].owner_block[v];
        if (ob == UINT32_MAX) { broken = true; continue; }
        const auto first = keys.begin() + long(vbase[ob]), last = keys.begin() + long(vbase[ob + 1]);
        const auto it = std::lower_bound(first, last, ts[t].key[v]);
        if (it == last || *it != ts[t].key[v]) { broken = true; continue; }
        indices[(tbase[b] + t) * 3 + size_t(v)] = uint32_t(it - keys.begin());
      }
    }
  });
  if (broken) return fail(ErrorCode::Internal, "marching cubes: a triangle refers to a vertex no block owns");
  MeshSet set = split_layers(layer, std::move(positions), std::move(normals), std::move(indices), volume.voxel_mm());
  name_layers(set, volume.tissues());
  return set;
}

}  // namespace sonovox
