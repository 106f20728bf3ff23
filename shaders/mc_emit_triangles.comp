#version 460
// Marching cubes, pass 4: each block's triangles; a corner's vertex is found by binary search among the
// sorted slot keys of the block that owns its edge.
#include "mesh_mc_common.glsl"

layout(std430, set = 0, binding = kMcBindingOffsets) readonly buffer Offsets { uint offsets[]; };
layout(std430, set = 0, binding = kMcBindingKeys) readonly buffer Keys { uint keys[]; };
layout(std430, set = 0, binding = kMcBindingTriangles) writeonly buffer Triangles { uint triangles[]; };

// Index of the vertex with `key` in block `owner` (0xFFFFFFFF if it has none: a bug).
uint find_vertex(uint owner, uint key) {
  uint lo = offsets[owner * 2u], hi = offsets[owner * 2u + 2u];
  while (lo < hi) {
    uint mid = (lo + hi) >> 1;
    if (keys[mid] < key) lo = mid + 1u; else hi = mid;
  }
  return (lo < offsets[owner * 2u + 2u] && keys[lo] == key) ? lo : 0xFFFFFFFFu;
}

void main() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (i >= pc.dispatch.count) return;
  uint block = pc.first_block + i;
  load_block(block);
  uint t = offsets[block * 2u + 1u];
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        load_corners(x, y, z);
        for (uint s = 0u; s < 8u; ++s) {
          uint layer;
          uint m = surface_case(s, layer);
          if (m == 0u) break;
          uint n = table[m];
          for (uint k = 0u; k < n * 3u; ++k) {
            uint e = table[kMcTableEdges + m * 36u + k];
            ivec3 o = ivec3(x, y, z) + edge_origin(e);
            uint nb = uint(o.x >= 8) | (uint(o.y >= 8) << 1) | (uint(o.z >= 8) << 2);
            ivec3 c = edge_origin(e);
            uint side = pc.skin != 0u ? 0u : (corners[c.x | (c.y << 1) | (c.z << 2)] == layer ? 0u : 1u);
            uint owner = owners[block * 12u + nb];
            triangles[(t - pc.triangle_offset) * 3u + (k % 3u)] = find_vertex(owner, slot_key(o & 7, e >> 2, side));
            if (k % 3u == 2u) ++t;
          }
        }
      }
}
