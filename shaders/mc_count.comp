#version 460
// Marching cubes, pass 1 (classify + count): vertices and triangles of each cube block.
#include "mesh_mc_common.glsl"

layout(std430, set = 0, binding = kMcBindingCounts) writeonly buffer Counts { uint counts[]; };

void main() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (i >= pc.dispatch.count) return;
  uint block = pc.first_block + i;
  load_block(block);
  uint nv = 0u, nt = 0u;
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        load_corners(x, y, z);
        for (int a = 0; a < 3; ++a) nv += bitCount(edge_sides(corners[0], corners[1 << a]));
        for (uint s = 0u; s < 8u; ++s) {
          uint layer;
          uint m = surface_case(s, layer);
          if (m == 0u) break;
          nt += table[m];
        }
      }
  counts[block * 2u] = nv;
  counts[block * 2u + 1u] = nt;
}
