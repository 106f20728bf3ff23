#version 460
// Marching cubes, labels mode, pass 0: the labels among each block's cube corners (local voxels
// [0, 8]^3), as 256 bits; the CPU makes one pair per wanted label of each block from them.
#extension GL_GOOGLE_include_directive : require
#include "mesh_mc_rows.glsl"

layout(std430, set = 0, binding = kMcBindingLabelSets) writeonly buffer LabelSets { uint label_sets[]; };

uint sets[8];
void add(uint label) { sets[label >> 5u] |= 1u << (label & 31u); }
void add_word(uint w, uint count) {
  for (uint k = 0u; k < count; ++k) add((w >> (8u * k)) & 0xffu);
}

void main() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (i >= pc.dispatch.count) return;
  uint block = pc.first + i;
  for (uint k = 0u; k < 8u; ++k) sets[k] = 0u;
  for (uint X = 0u; X <= 8u; ++X)
    for (uint Y = 0u; Y <= 8u; ++Y) {
      uint b = (X >= 8u ? 2u : 1u) + 3u * (Y >= 8u ? 2u : 1u);
      uint x = X & 7u, y = Y & 7u;
      uint mid = neighbors[block * 27u + b + 9u], hi = neighbors[block * 27u + b + 18u];
      if ((mid & kMcUniformBit) != 0u) add(mid & 0xffu);
      else {
        add_word(leaf_word(mid, x, y, 0u), 4u);
        add_word(leaf_word(mid, x, y, 1u), 4u);
      }
      add((hi & kMcUniformBit) != 0u ? hi & 0xffu : leaf_word(hi, x, y, 0u) & 0xffu);  // z = 8
    }
  for (uint k = 0u; k < 8u; ++k) label_sets[block * 8u + k] = sets[k];
}
