#version 460
// Test kernel for engine/gpu: out[i] = (i * 2654435761u) ^ seed, one element per invocation.
// The element index comes from DispatchBase so dispatch_1d() may split the launch (see sonovox_shared.h).
#extension GL_GOOGLE_include_directive : require
#include "sonovox_shared.h"

layout(local_size_x_id = kSpecLocalSizeX) in;

layout(std430, set = 0, binding = kTestFillBindingOut) writeonly buffer Out { uint values[]; };

layout(push_constant, std430) uniform Push { TestFillPush pc; };

void main() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (i >= pc.dispatch.count) return;
  values[i] = (i * 2654435761u) ^ pc.seed;
}
