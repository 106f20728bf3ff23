#version 460
// TranslationMapping: rest = posed - offset (a rigidly moved body), in place.
#extension GL_GOOGLE_include_directive : require
#include "us_shared.h"
layout(local_size_x_id = kSpecLocalSizeX) in;
layout(std430, set = 0, binding = 0) buffer Points { vec4 points[]; };
layout(push_constant, std430) uniform Push { UsTranslatePush pc; };

void main() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (i >= pc.dispatch.count) return;
  points[i].xyz -= pc.offset_mm.xyz;
}
