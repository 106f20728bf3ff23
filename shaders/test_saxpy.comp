#version 460
// Test kernel for engine/gpu with three storage buffers and parameters in push constants:
// out[i] = a[i] * scale + b[i] + bias (uint arithmetic, wraps modulo 2^32, so the CPU check is exact).
#extension GL_GOOGLE_include_directive : require
#include "sonovox_shared.h"

layout(local_size_x_id = kSpecLocalSizeX) in;

layout(std430, set = 0, binding = kTestSaxpyBindingA) readonly buffer A { uint a[]; };
layout(std430, set = 0, binding = kTestSaxpyBindingB) readonly buffer B { uint b[]; };
layout(std430, set = 0, binding = kTestSaxpyBindingOut) writeonly buffer Out { uint result[]; };

layout(push_constant, std430) uniform Push { TestSaxpyPush pc; };

void main() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (i >= pc.dispatch.count) return;
  result[i] = a[i] * pc.scale + b[i] + pc.bias;
}
