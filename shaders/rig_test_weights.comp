#version 460
// Test kernel (tests/rig/gpu_skin_weights.cpp): svx_rig_weights() at given rest points and owners, to
// compare with OwnershipField::weights_for_owner. points[i] = (x, y, z, owner joint as float).
#extension GL_GOOGLE_include_directive : require
#include "rig_shared.h"
#define SVX_RIG_JOINT_BINDING 0
#include "rig_weights.glsl"

layout(local_size_x_id = kSpecLocalSizeX) in;

layout(std430, set = 0, binding = 1) readonly buffer Points { vec4 points[]; };
layout(std430, set = 0, binding = 2) writeonly buffer Out { uvec4 out_joints_weights[]; };  // joints, weight bits

layout(push_constant, std430) uniform Push { DispatchBase dispatch; } pc;

void main() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (i >= pc.dispatch.count) return;
  uvec4 joints;
  vec4 weights;
  svx_rig_weights(uint(points[i].w), points[i].xyz, joints, weights);
  out_joints_weights[2u * i] = joints;
  out_joints_weights[2u * i + 1u] = floatBitsToUint(weights);
}
