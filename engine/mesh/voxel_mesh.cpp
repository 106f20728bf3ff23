// Cube and greedy meshes from the exposed-face rectangles of engine/mesh/voxel_faces.cpp.
#include "sonovox/mesh/voxel_mesh.h"

#include "mesh/mesh_internal.h"

namespace sonovox {

namespace {

// Appends one rectangle as a quad (4 corners, 2 triangles) facing out of its voxels.
void append_quad(SurfaceMesh& m, const mesh_internal::FaceRect& r, const LabelVolume& volume) {
  const int a = r.dir / 2;
  const bool positive = r.dir & 1;
  const int p = a == 0 ? 1 : 0, q = a == 2 ? 1 : 2;
  glm::dvec3 lo(r.min);
  lo[a] += positive ? 0.5 : -0.5;
  lo[p] -= 0.5;
  lo[q] -= 0.5;
  glm::dvec3 du(0), dv(0);
  du[p] = r.size_u;
  dv[q] = r.size_v;
  const glm::dvec3 c[4] = {lo, lo + du, lo + du + dv, lo + dv};
  glm::vec3 n(0);
  n[a] = positive ? 1.0f : -1.0f;
  // (p, q) in this order turns counter-clockwise about +x for a = 0, +z for a = 2 and -y for a = 1.
  const bool natural_positive = a != 1;
  const bool flip = natural_positive != positive;
  const uint32_t base = uint32_t(m.positions_mm.size());
  for (int k = 0; k < 4; ++k) {
    m.positions_mm.push_back(glm::vec3(volume.index_to_world(c[flip ? 3 - k : k])));
    m.normals.push_back(n);
  }
  for (uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + k);
}

}  // namespace

Result<MeshSet> mesh_voxels(const LabelVolume& volume, const VoxelMeshDesc& desc) {
  using namespace mesh_internal;
  const McMode mode = make_mode(desc.selection);
  const std::vector<FaceRect> rects = exposed_faces(volume, mode, desc.method == VoxelMethod::Greedy);
  if (rects.size() * 4 >= UINT32_MAX) {
    return fail(ErrorCode::OutOfMemory, "voxel mesh: ", rects.size(), " quads exceed 32-bit indices");
  }
  std::array<size_t, 256> per_layer{};
  for (const auto& r : rects) ++per_layer[r.layer];
  MeshSet set;
  set.voxel_mm = volume.voxel_mm();
  std::array<int, 256> slot;
  slot.fill(-1);
  for (int l = 0; l < 256; ++l) {
    if (!per_layer[size_t(l)]) continue;
    slot[size_t(l)] = int(set.layers.size());
    SurfaceMesh m;
    m.label = uint8_t(l);
    m.positions_mm.reserve(per_layer[size_t(l)] * 4);
    m.normals.reserve(per_layer[size_t(l)] * 4);
    m.indices.reserve(per_layer[size_t(l)] * 6);
    set.layers.push_back(std::move(m));
  }
  for (const auto& r : rects) append_quad(set.layers[size_t(slot[r.layer])], r, volume);
  name_layers(set, volume.tissues());
  return set;
}

std::array<uint64_t, 256> count_exposed_faces(const LabelVolume& volume, const LayerSelection& selection) {
  return mesh_internal::count_faces(volume, mesh_internal::make_mode(selection));
}

}  // namespace sonovox
