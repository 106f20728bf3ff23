#version 460
// nano_sample.comp through a buffer device address: labels[i] = label(points[i].xyz) for grids larger than
// one storage-buffer binding may span.
#extension GL_GOOGLE_include_directive : require
#include "sonovox_shared.h"

layout(local_size_x_id = kSpecLocalSizeX) in;

layout(std430, set = 0, binding = kNanoSampleBdaBindingPoints) readonly buffer Points { ivec4 points[]; };
layout(std430, set = 0, binding = kNanoSampleBdaBindingOut) writeonly buffer Labels { uint labels[]; };

layout(push_constant, std430) uniform Push { NanoSampleBdaPush pc; };

#define SVX_NANO_BDA
#include "nano_labels.glsl"

void main() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (i >= pc.dispatch.count) return;
  svx_nano_words = SvxNanoWords(pc.grid_address.xy);
  pnanovdb_readaccessor_t acc = svx_labels_accessor();
  labels[i] = svx_label_at(acc, points[i].xyz);
}
