#version 460
// Marching cubes, pass 3 (after the scan): each pair's welded vertices (on the 1/2 level of the
// box-filtered membership, membership-gradient normals) and its triangles, whose corners' indices are
// ranks in the owning pair's row masks (mesh_mc_rows.glsl), counted from the first vertex of the layer.
#extension GL_GOOGLE_include_directive : require
#include "mesh_mc_rows.glsl"

layout(std430, set = 0, binding = kMcBindingRowMasks0) readonly buffer RowMasks0 { uint row_masks0[]; };
layout(std430, set = 0, binding = kMcBindingRowMasks1) readonly buffer RowMasks1 { uint row_masks1[]; };
layout(std430, set = 0, binding = kMcBindingPrefix) readonly buffer Prefix { uint prefix[]; };
layout(std430, set = 0, binding = kMcBindingOffsets) readonly buffer Offsets { uint offsets[]; };
layout(std430, set = 0, binding = kMcBindingBlockPairs) readonly buffer BlockPairs { uint block_pairs[]; };
layout(std430, set = 0, binding = kMcBindingPairEntries) readonly buffer PairEntries { uint pair_entries[]; };
layout(std430, set = 0, binding = kMcBindingLayerBase) readonly buffer LayerBase { uint layer_base[]; };
layout(std430, set = 0, binding = kMcBindingPositions) writeonly buffer Positions { float positions[]; };
layout(std430, set = 0, binding = kMcBindingNormals) writeonly buffer Normals { float normals[]; };
layout(std430, set = 0, binding = kMcBindingTriangles) writeonly buffer Triangles { uint triangles[]; };

int member(ivec3 p) { return int((rows[(p.x + 1) * 11 + p.y + 1] >> uint(p.z + 1)) & 1u); }

// Body voxels among the 27 around p (p in [0, 8]^3): bits p.z - 1 .. p.z + 1 of nine rows.
int box_count(ivec3 p) {
  int n = 0;
  for (int dx = 0; dx < 3; ++dx)
    for (int dy = 0; dy < 3; ++dy) n += bitCount((rows[(p.x + dx) * 11 + p.y + dy] >> uint(p.z)) & 7u);
  return n;
}

// Central difference of the membership at p.
ivec3 gradient(ivec3 p) {
  return ivec3(member(p + ivec3(1, 0, 0)) - member(p - ivec3(1, 0, 0)),
               member(p + ivec3(0, 1, 0)) - member(p - ivec3(0, 1, 0)),
               member(p + ivec3(0, 0, 1)) - member(p - ivec3(0, 0, 1)));
}

// The pair of block `block` for `label` (skin: pair = block). Every vertex a triangle names has one.
uint pair_of(uint block, uint label) {
  if (kSkin != 0u) return block;
  uint k = block_pairs[block], end = block_pairs[block + 1u];
  while (k + 1u < end && (pair_entries[k] >> 24u) != label) ++k;
  return pair_entries[k] & 0xffffffu;
}

uint row_mask(uint pair, uint r) {
  return pair < kMaskSplit ? row_masks0[pair * 64u + r] : row_masks1[(pair - kMaskSplit) * 64u + r];
}

// Global index of the vertex on edge `axis` of cube o (local, [0, 7]^3) of pair `pair`.
uint vertex_index(uint pair, ivec3 o, uint axis) {
  uint r = uint(o.x * 8 + o.y), bit = axis * 8u + uint(o.z);
  uint before = (prefix[pair * 32u + (r >> 1u)] >> ((r & 1u) * 16u)) & 0xffffu;
  return offsets[pair * 2u] + before + uint(bitCount(row_mask(pair, r) & ((1u << bit) - 1u)));
}

void main() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (i >= pc.dispatch.count) return;
  uint pair = pc.first + i, block = pair_block(pair), label = pair_label(pair);
  load_rows(block, label);
  const ivec3 origin = block_origin(block);
  const uint base = layer_base[label];
  uint v = offsets[pair * 2u], t = offsets[pair * 2u + 1u];
  for (int r = 0; r < 64; ++r) {
    int x = r >> 3, y = r & 7;
    uint r00 = row(x, y), r10 = row(x + 1, y), r01 = row(x, y + 1), r11 = row(x + 1, y + 1);
    uint mask = slot_mask(r00, r10, r01);
    while (mask != 0u) {  // vertices in slot order: the ranks vertex_index() counts
      uint bit = uint(findLSB(mask));
      mask &= mask - 1u;
      uint a = bit >> 3u;
      ivec3 p = ivec3(x, y, int(bit & 7u));
      ivec3 unit = ivec3(a == 0u, a == 1u, a == 2u);
      vec3 n = -vec3(gradient(p) + gradient(p + unit));
      float len = length(n);
      n = len > 1e-6 ? n / len : vec3(unit) * (member(p) != 0 ? 1.0 : -1.0);
      vec3 ijk = vec3(origin + p) + crossing(box_count(p), box_count(p + unit)) * vec3(unit);
      vec3 pos = pc.origin_voxel.xyz + pc.origin_voxel.w * ijk;
      uint at = (v - pc.vertex_offset) * 3u;
      positions[at] = pos.x; positions[at + 1u] = pos.y; positions[at + 2u] = pos.z;
      normals[at] = n.x; normals[at + 1u] = n.y; normals[at + 2u] = n.z;
      ++v;
    }
    uint surf = surface_cubes(r00, r10, r01, r11);
    while (surf != 0u) {
      uint z = uint(findLSB(surf));
      surf &= surf - 1u;
      uint m = cube_case(r00, r10, r01, r11, z);
      uint k3 = table[m] * 3u;
      for (uint k = 0u; k < k3; ++k) {
        uint e = table[kMcTableEdges + m * 36u + k];
        ivec3 o = ivec3(x, y, int(z)) + edge_origin(e);
        uint nb = uint(o.x >= 8) | (uint(o.y >= 8) << 1) | (uint(o.z >= 8) << 2);
        uint owner = nb == 0u ? pair : pair_of(owners[block * 12u + nb], label);
        triangles[(t - pc.triangle_offset) * 3u + (k % 3u)] = vertex_index(owner, o & 7, e >> 2) - base;
        if (k % 3u == 2u) ++t;
      }
    }
  }
}
