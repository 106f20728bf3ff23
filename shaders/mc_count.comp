#version 460
// Marching cubes, pass 1 (classify + count): vertices and triangles of each cube block.
#extension GL_GOOGLE_include_directive : require
#include "mesh_mc_common.glsl"

layout(std430, set = 0, binding = kMcBindingCounts) writeonly buffer Counts { uint counts[]; };
layout(std430, set = 0, binding = kMcBindingCubeMasks) writeonly buffer CubeMasks { uint cube_masks[]; };

void main() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (i >= pc.dispatch.count) return;
  uint block = pc.first_block + i;
  load_block(block);
  uint nv = 0u, nt = 0u, tri_bits = 0u, vert_bits = 0u;
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        if (x == 0) {
          load_corners(x, y, z);
        } else {  // slide along x: the previous cube's +x corners are this cube's -x corners
          for (int i = 0; i < 8; i += 2) corners[i] = corners[i + 1];
          for (int i = 1; i < 8; i += 2) corners[i] = label_at(x + 1, y + ((i >> 1) & 1), z + ((i >> 2) & 1));
        }
        uint cv = 0u, ct = 0u;
        for (int a = 0; a < 3; ++a) cv += bitCount(edge_sides(corners[0], corners[1 << a]));
        for (uint s = 0u; s < 8u; ++s) {
          uint layer;
          uint m = surface_case(s, layer);
          if (m == 0u) break;
          ct += table[m];
        }
        nv += cv;
        nt += ct;
        // Cubes with work, for the emit passes to skip the rest.
        uint c = uint((z * 8 + y) * 8 + x);
        tri_bits |= uint(ct != 0u) << (c & 31u);
        vert_bits |= uint(cv != 0u) << (c & 31u);
        if ((c & 31u) == 31u) {
          cube_masks[block * 32u + (c >> 5)] = tri_bits;
          cube_masks[block * 32u + 16u + (c >> 5)] = vert_bits;
          tri_bits = 0u;
          vert_bits = 0u;
        }
      }
  counts[block * 2u] = nv;
  counts[block * 2u + 1u] = nt;
}
