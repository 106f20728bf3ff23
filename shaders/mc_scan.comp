#version 460
// Marching cubes, pass 2: exclusive prefix sums of the per-pair counts (one invocation; the pair
// count is a few hundred thousand, a few milliseconds even on lavapipe), totals in the last pair.
#extension GL_GOOGLE_include_directive : require
#include "mesh_shared.h"

layout(local_size_x = 1) in;
layout(std430, set = 0, binding = kMcBindingCounts) readonly buffer Counts { uint counts[]; };
layout(std430, set = 0, binding = kMcBindingOffsets) writeonly buffer Offsets { uint offsets[]; };
layout(push_constant, std430) uniform Push { McPush pc; };

void main() {
  uint v = 0u, t = 0u;
  for (uint b = 0u; b < pc.total; ++b) {
    offsets[b * 2u] = v;
    offsets[b * 2u + 1u] = t;
    v += counts[b * 2u];
    t += counts[b * 2u + 1u];
  }
  offsets[pc.total * 2u] = v;
  offsets[pc.total * 2u + 1u] = t;
}
