#version 460
// Marching cubes, pass 4: each block's triangles; a corner's vertex is found by binary search among the
// sorted slot keys of the block that owns its edge.
#extension GL_GOOGLE_include_directive : require
#include "mesh_mc_common.glsl"

layout(std430, set = 0, binding = kMcBindingCubeMasks) readonly buffer CubeMasks { uint cube_masks[]; };
layout(std430, set = 0, binding = kMcBindingOffsets) readonly buffer Offsets { uint offsets[]; };
layout(std430, set = 0, binding = kMcBindingKeys) readonly buffer Keys { uint keys[]; };
layout(std430, set = 0, binding = kMcBindingKeys1) readonly buffer Keys1 { uint keys1[]; };

uint key_at(uint v) { return v < kKeysSplit ? keys[v] : keys1[v - kKeysSplit]; }
layout(std430, set = 0, binding = kMcBindingTriangles) writeonly buffer Triangles { uint triangles[]; };

// Index of the vertex with `key` in block `owner` (0xFFFFFFFF if it has none: a bug).
uint find_vertex(uint owner, uint key) {
  uint lo = offsets[owner * 2u], hi = offsets[owner * 2u + 2u];
  while (lo < hi) {
    uint mid = (lo + hi) >> 1;
    if (key_at(mid) < key) lo = mid + 1u; else hi = mid;
  }
  return (lo < offsets[owner * 2u + 2u] && key_at(lo) == key) ? lo : 0xFFFFFFFFu;
}

void main() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (i >= pc.dispatch.count) return;
  uint block = pc.first_block + i;
  load_block(block);
  uint t = offsets[block * 2u + 1u];
  for (uint w = 0u; w < 16u; ++w) {
    uint bits = cube_masks[block * 32u + w];
    while (bits != 0u) {  // cubes with triangles, ascending
        uint c = w * 32u + uint(findLSB(bits));
        bits &= bits - 1u;
        int x = int(c & 7u), y = int((c >> 3) & 7u), z = int(c >> 6);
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
            ivec3 co = edge_origin(e);
            uint side = pc.skin != 0u ? 0u : (corners[co.x | (co.y << 1) | (co.z << 2)] == layer ? 0u : 1u);
            uint owner = owners[block * 12u + nb];
            triangles[(t - pc.triangle_offset) * 3u + (k % 3u)] = find_vertex(owner, slot_key(o & 7, e >> 2, side));
            if (k % 3u == 2u) ++t;
          }
        }
      }
  }
}
