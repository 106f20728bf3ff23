// Marching cubes over (block, surface) pairs, in bit operations on membership rows: the GLSL mirror of
// engine/mesh/mc_cpu.cpp (the CPU reference). Shared by mc_count.comp and mc_emit.comp (the including
// .comp enables GL_GOOGLE_include_directive).
//
// A pair's membership (skin: body; labels: label == L) is loaded once into 11 x 11 rows along z covering
// local voxels [-1, 9]^3 (the cubes' corners and the 27-voxel boxes around them); a case, an owned edge
// and a box count are then a few shifts, masks and bit counts. A vertex's slot is (row x * 8 + y, bit
// axis * 8 + z) and its index is the pair's vertex offset plus the bits set before it (the count pass
// stores the rows' masks and their prefix counts), so triangles need neither keys nor a search.
#include "mesh_shared.h"

layout(local_size_x_id = kSpecLocalSizeX) in;
layout(constant_id = kMcSpecSkin) const uint kSkin = 1u;  // 1: skin (leaves are bits), 0: labels
layout(constant_id = kMcSpecMaskSplit) const uint kMaskSplit = kMcPairsPerMaskBinding;

layout(std430, set = 0, binding = kMcBindingNeighbors) readonly buffer Neighbors { uint neighbors[]; };
layout(std430, set = 0, binding = kMcBindingOwners) readonly buffer Owners { uint owners[]; };
layout(std430, set = 0, binding = kMcBindingLeaves0) readonly buffer Leaves0 { uint leaves0[]; };
layout(std430, set = 0, binding = kMcBindingLeaves1) readonly buffer Leaves1 { uint leaves1[]; };
layout(std430, set = 0, binding = kMcBindingTable) readonly buffer Table { uint table[]; };
layout(std430, set = 0, binding = kMcBindingPairs) readonly buffer Pairs { uint pairs[]; };

layout(push_constant, std430) uniform Push { McPush pc; };


// Labels: word k (z = 4k .. 4k + 3) of column (x, y) of leaf e; OpenVDB's leaf order, offset = x << 6 | y << 3 | z.
uint leaf_word(uint e, uint x, uint y, uint k) {
  uint w = x * 16u + y * 2u + k;
  return e < kMcLeavesPerBinding ? leaves0[e * 128u + w] : leaves1[(e - kMcLeavesPerBinding) * 128u + w];
}

// Bit i: byte i of w equals `label`.
uint equal_bytes(uint w, uint label) {
  uint x = w ^ (label * 0x01010101u);
  uint eq = (~((((x & 0x7f7f7f7fu) + 0x7f7f7f7fu) | x)) & 0x80808080u) >> 7u;
  return (eq | (eq >> 7u) | (eq >> 14u) | (eq >> 21u)) & 0xfu;
}

// Membership along z of column (x, y) of neighbour entry e: bit z for z in [z0, z0 + 4 * words).
uint column(uint e, uint x, uint y, uint label, uint k0, uint words) {
  if ((e & kMcUniformBit) != 0u) {
    uint v = e & 0xffu;
    return (kSkin != 0u ? v != 0u : v == label) ? 0xffu : 0u;
  }
  if (kSkin != 0u) return (leaves0[e * 16u + x * 2u + (y >> 2u)] >> ((y & 3u) * 8u)) & 0xffu;
  uint bits = 0u;
  for (uint k = k0; k < k0 + words; ++k) bits |= equal_bytes(leaf_word(e, x, y, k), label) << (4u * k);
  return bits;
}

// Row (X, Y) of a block, X and Y in [-1, 9]: bit Z + 1 = membership of local voxel (X, Y, Z), Z in [-1, 9],
// from the neighbour entries below, beside and above it (neighbors[block * 27 + nb_slot(X, Y) + 9 dz]).
uint nb_slot(int X, int Y) { return uint((X < 0 ? 0 : (X >= 8 ? 2 : 1)) + 3 * (Y < 0 ? 0 : (Y >= 8 ? 2 : 1))); }
uint load_row_from(uint below, uint mid, uint above, int X, int Y, uint label) {
  uint x = uint(X & 7), y = uint(Y & 7);
  return ((column(below, x, y, label, 1u, 1u) >> 7u) & 1u) | (column(mid, x, y, label, 0u, 2u) << 1u) |
         ((column(above, x, y, label, 0u, 1u) & 3u) << 9u);
}

uint load_row(uint block, int X, int Y, uint label) {
  uint b = block * 27u + nb_slot(X, Y);
  return load_row_from(neighbors[b], neighbors[b + 9u], neighbors[b + 18u], X, Y, label);
}

// The count pass's rows: rows[(X + 1) * 11 + Y + 1] = row (X, Y), loaded region by region (the nine
// X, Y ranges that share neighbour entries), so each entry is read once, not once a row.
uint rows[121];
void load_rows(uint block, uint label) {
  for (int bx = 0; bx < 3; ++bx) {
    for (int by = 0; by < 3; ++by) {
      uint b = block * 27u + uint(bx + 3 * by);
      uint below = neighbors[b], mid = neighbors[b + 9u], above = neighbors[b + 18u];
      int x0 = bx == 0 ? -1 : (bx == 1 ? 0 : 8), x1 = bx == 0 ? -1 : (bx == 1 ? 7 : 9);
      int y0 = by == 0 ? -1 : (by == 1 ? 0 : 8), y1 = by == 0 ? -1 : (by == 1 ? 7 : 9);
      for (int X = x0; X <= x1; ++X)
        for (int Y = y0; Y <= y1; ++Y) rows[(X + 1) * 11 + Y + 1] = load_row_from(below, mid, above, X, Y, label);
    }
  }
}

// Row (x, y) with bit z = local z, z in [0, 9].
uint row(int x, int y) { return rows[(x + 1) * 11 + y + 1] >> 1u; }

// Edges owned by the cubes of row (x, y) whose ends differ: bit axis * 8 + z.
uint slot_mask(uint r00, uint r10, uint r01) {
  return ((r00 ^ r10) & 0xffu) | (((r00 ^ r01) & 0xffu) << 8u) | (((r00 ^ (r00 >> 1u)) & 0xffu) << 16u);
}

// Cubes of row (x, y) with corners in and out of the surface's set: bit z.
uint surface_cubes(uint r00, uint r10, uint r01, uint r11) {
  uint a = r00 & r10 & r01 & r11, o = r00 | r10 | r01 | r11;
  return (o | (o >> 1u)) & ~(a & (a >> 1u)) & 0xffu;
}

// Marching-cubes case of cube z of row (x, y): bit i = corner (x + (i & 1), y + (i >> 1 & 1), z + (i >> 2)).
uint cube_case(uint r00, uint r10, uint r01, uint r11, uint z) {
  uint lo = ((r00 >> z) & 1u) | (((r10 >> z) & 1u) << 1u) | (((r01 >> z) & 1u) << 2u) | (((r11 >> z) & 1u) << 3u);
  z += 1u;
  uint hi = ((r00 >> z) & 1u) | (((r10 >> z) & 1u) << 1u) | (((r01 >> z) & 1u) << 2u) | (((r11 >> z) & 1u) << 3u);
  return lo | (hi << 4u);
}

// First corner of cube edge e (kMcTableEdges' numbering: axis e >> 2, offsets (e & 1, e >> 1 & 1)).
ivec3 edge_origin(uint e) {
  int a = int(e >> 2), u = int(e & 1u), v = int((e >> 1) & 1u);
  return a == 0 ? ivec3(0, u, v) : (a == 1 ? ivec3(u, 0, v) : ivec3(u, v, 0));
}

// edge_crossing() of engine/mesh/mc_cpu.cpp: the 1/2 level of the box-filtered membership, from the
// 27-voxel membership counts n0, n1 of the edge's ends.
float crossing(int n0, int n1) {
  if (n0 == n1) return 0.5;
  return clamp((13.5 - float(n0)) / float(n1 - n0), kMcMinCrossing, 1.0 - kMcMinCrossing);
}

ivec3 block_origin(uint block) {
  return 8 * ivec3(int(owners[block * 12u + 8u]), int(owners[block * 12u + 9u]), int(owners[block * 12u + 10u]));
}

uint pair_block(uint pair) { return pairs[pair] & 0xffffffu; }
uint pair_label(uint pair) { return pairs[pair] >> 24u; }
