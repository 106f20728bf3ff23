#pragma once
// Private to engine/mesh and its tests: the pieces of the meshers, tested directly.
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include "sonovox/mesh/surface_mesh.h"
#include "mesh/mesh_layout.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox::mesh_internal {

// ---- marching-cubes case table ------------------------------------------------------------------
// Corner c of a cube sits at offset (c & 1, c >> 1 & 1, c >> 2 & 1). Edge e runs along axis a = e / 4
// from the corner at edge_origin(e) to that corner + unit(a); e % 4 = u | v << 1 gives the two other
// coordinates (for a = 0: y, z; a = 1: x, z; a = 2: x, y).
inline constexpr int kMaxCaseTriangles = 12;
struct CaseTable {
  std::array<uint8_t, 256> triangle_count{};
  std::array<std::array<uint8_t, kMaxCaseTriangles * 3>, 256> edges{};  // 3 edge ids per triangle
};
glm::ivec3 edge_origin(int edge);
int edge_axis(int edge);
int edge_corner(int edge, int end);  // corner index of the edge's start (0) or end (1)
// The table, generated once: on each face the runs of inside corners are cut off by one segment each
// (an ambiguous face keeps its two inside corners apart), the segments close into loops, each loop is
// triangulated without a chord lying in a cube face, and triangles face from inside to outside.
const CaseTable& case_table();

// ---- the sparse grid as blocks for marching cubes -----------------------------------------------
// A "cube block" b holds the 8^3 cubes whose first corner is a voxel of the 8^3 block at 8*b; its
// cubes read voxels 8*b .. 8*b + 8, and normals one voxel further on each side, so each cube block
// lists its 27 neighbouring voxel blocks: a leaf's index in `leaf_labels` or a uniform value.
inline constexpr uint32_t kUniformBit = 0x80000000u;  // neighbour entry: uniform block, value in low 8 bits
struct BrickSet {
  std::vector<glm::ivec3> blocks;       // candidate cube blocks, sorted by (z, y, x)
  std::vector<uint32_t> neighbors;      // 27 per block: (dx+1) + 3 (dy+1) + 9 (dz+1)
  std::vector<uint32_t> owner_blocks;   // 8 per block: index of block b + (i&1, i>>1&1, i>>2&1) or UINT32_MAX
  // Per leaf, OpenVDB's order inside a leaf (offset = x << 6 | y << 3 | z), inactive voxels as air:
  std::vector<uint32_t> leaf_labels;    // BrickLeaves::Labels: 128 words (512 labels, 4 per word)
  std::vector<uint32_t> leaf_bits;      // BrickLeaves::Bits: 16 words (bit offset & 31 of word offset >> 5: body)
  uint32_t leaves = 0;
  double voxel_mm = 1.0;
  glm::dvec3 origin_mm{0.0};
  uint32_t leaf_count() const { return leaves; }
};
enum class BrickLeaves { Labels, Bits };
// Candidate blocks: those whose window touches a leaf or crosses a tile's boundary; in skin mode only
// those whose window holds both air and body. `leaves` says how the leaves' voxels are stored (the
// skin's GPU path reads membership bits only).
BrickSet build_bricks(const LabelVolume& volume, bool skin, BrickLeaves leaves = BrickLeaves::Labels);
// Label at local voxel (x, y, z) in [-1, 9] of cube block `block`.
uint8_t brick_label(const BrickSet& bricks, uint32_t block, int x, int y, int z);

// ---- the per-block marching-cubes kernel (the GPU's mc_*.comp mirror it) -------------------------
// Vertex slot of a block: cube (x, y, z) owns the three edges leaving its first corner; each edge has
// a vertex for the surface of its start's label (side 0) and of its end's (side 1). Skin mode: side 0.
inline uint32_t slot_key(int x, int y, int z, int axis, int side) {
  return uint32_t(((z * 8 + y) * 8 + x) * 6 + axis * 2 + side);
}
struct McCounts {
  uint32_t vertices = 0;
  uint32_t triangles = 0;
};
struct McMode {
  bool skin = true;
  std::array<bool, 256> wanted{};  // labels mode
};
// Where a vertex sits along its edge (0: start, 1: end) from the 27-voxel membership counts n0, n1 of the
// edge's ends: the 1/2 level of the box-filtered membership, kept within [kMinCrossing, 1 - kMinCrossing].
inline constexpr double kMinCrossing = 0.1;  // = kMcMinCrossing of shaders/mesh_shared.h
double edge_crossing(int n0, int n1);
McCounts count_block(const BrickSet& bricks, uint32_t block, const McMode& mode);
// Emits one block's vertices (keys ascending) and triangles; a triangle's vertex in another block is
// given as (owner block, key) and resolved by `resolve`.
struct McVertex {
  uint32_t key;
  uint8_t layer;
  glm::vec3 position_mm;
  glm::vec3 normal;
};
struct McTriangle {
  uint8_t layer;
  std::array<uint32_t, 3> owner_block;
  std::array<uint32_t, 3> key;
};
void emit_block(const BrickSet& bricks, uint32_t block, const McMode& mode, std::vector<McVertex>& vertices,
                std::vector<McTriangle>& triangles);

// Splits a combined mesh (vertices tagged with their layer; triangles never mix layers) into layers.
MeshSet split_layers(const std::vector<uint8_t>& vertex_layer, std::vector<glm::vec3>&& positions,
                     std::vector<glm::vec3>&& normals, std::vector<uint32_t>&& indices, double voxel_mm);

// ---- exposed voxel faces -------------------------------------------------------------------------
// One rectangle of voxel faces: `dir` = axis * 2 + (positive side ? 1 : 0); `min` is the first voxel,
// the rectangle spans `size` voxels along the two other axes (in increasing axis order).
struct FaceRect {
  glm::ivec3 min;
  uint8_t dir;
  uint8_t layer;
  uint16_t size_u, size_v;
};
// Visits every leaf and tile; `merge` merges coplanar faces (greedy), else every rect is 1x1.
// Rects come in a deterministic order.
std::vector<FaceRect> exposed_faces(const LabelVolume& volume, const McMode& mode, bool merge);
std::array<uint64_t, 256> count_faces(const LabelVolume& volume, const McMode& mode);
// Greedy merge of one S x S mask of layer ids (0xFFFF = no face) into rectangles: calls out(u, v, w, h, id).
void greedy_rectangles(std::vector<uint16_t>& mask, int size,
                       const std::function<void(int, int, int, int, uint16_t)>& out);

McMode make_mode(const LayerSelection& selection);

// Tests only: when non-zero, the GPU mesher emits its outputs in chunks of at most this many bytes per
// binding instead of the device's storage-buffer range (so small grids exercise the chunking).
uint64_t& gpu_output_chunk_bytes_for_tests();
// Tests only: when non-zero, the pair where the GPU's row masks move to their second binding.
uint32_t& gpu_mask_split_for_tests();
// Tests only: when true, the GPU mesher copies its leaves into a buffer and emits into shared buffers
// that it copies out, even where the device could read and write the arrays in place.
bool& gpu_copy_outputs_for_tests();
// Tests only: when true, the emit pass writes through storage-buffer bindings even where the device
// has buffer device addresses.
bool& gpu_emit_bindings_for_tests();

}  // namespace sonovox::mesh_internal
