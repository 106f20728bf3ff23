#version 460
// Samples the NanoVDB label grid at a list of index coordinates: labels[i] = label(points[i].xyz).
// Used by tests/gpu to check the GPU grid against the CPU grid exactly.
#extension GL_GOOGLE_include_directive : require
#include "sonovox_shared.h"

layout(local_size_x_id = kSpecLocalSizeX) in;

layout(std430, set = 0, binding = kNanoSampleBindingGrid) readonly buffer NanoGrid { uint pnanovdb_buf_data[]; };
layout(std430, set = 0, binding = kNanoSampleBindingPoints) readonly buffer Points { ivec4 points[]; };
layout(std430, set = 0, binding = kNanoSampleBindingOut) writeonly buffer Labels { uint labels[]; };

layout(push_constant, std430) uniform Push { NanoSamplePush pc; };

#include "nano_labels.glsl"

void main() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (i >= pc.dispatch.count) return;
  pnanovdb_readaccessor_t acc = svx_labels_accessor();
  labels[i] = svx_label_at(acc, points[i].xyz);
}
