#version 460
// Marching cubes, pass 1 (classify + count): each pair's vertices and triangles, and its rows' owned-edge
// masks with their prefix counts of vertices and triangles (mesh_mc_rows.glsl).
#extension GL_GOOGLE_include_directive : require
#include "mesh_mc_rows.glsl"

layout(std430, set = 0, binding = kMcBindingCounts) writeonly buffer Counts { uint counts[]; };
layout(std430, set = 0, binding = kMcBindingRowMasks0) writeonly buffer RowMasks0 { uint row_masks0[]; };
layout(std430, set = 0, binding = kMcBindingRowMasks1) writeonly buffer RowMasks1 { uint row_masks1[]; };
layout(std430, set = 0, binding = kMcBindingPrefix) writeonly buffer Prefix { uint prefix[]; };
layout(std430, set = 0, binding = kMcBindingTrianglePrefix) writeonly buffer TrianglePrefix { uint triangle_prefix[]; };

void main() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (i >= pc.dispatch.count) return;
  uint pair = pc.first + i;
  load_rows(pair_block(pair), pair_label(pair));
  uint nv = 0u, nt = 0u, even = 0u, even_t = 0u;
  for (int r = 0; r < 64; ++r) {
    int x = r >> 3, y = r & 7;
    uint r00 = row(x, y), r10 = row(x + 1, y), r01 = row(x, y + 1), r11 = row(x + 1, y + 1);
    uint mask = slot_mask(r00, r10, r01);
    if (pair < kMaskSplit) row_masks0[pair * 64u + uint(r)] = mask;
    else row_masks1[(pair - kMaskSplit) * 64u + uint(r)] = mask;
    if ((r & 1) == 0) {
      even = nv;
      even_t = nt;
    } else {
      prefix[pair * 32u + uint(r >> 1)] = even | (nv << 16u);
      triangle_prefix[pair * 32u + uint(r >> 1)] = even_t | (nt << 16u);
    }
    nv += uint(bitCount(mask));
    uint surf = surface_cubes(r00, r10, r01, r11);
    while (surf != 0u) {
      uint z = uint(findLSB(surf));
      surf &= surf - 1u;
      nt += table[cube_case(r00, r10, r01, r11, z)];
    }
  }
  counts[pair * 2u] = nv;
  counts[pair * 2u + 1u] = nt;
}
