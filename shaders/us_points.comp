#version 460
// Posed-space sample points: points[(line * phys_samples + k) * E + e] for physical sample k (centre at
// (k + 0.5) * sample_mm along the line) and elevation sample e across the slice thickness.
#extension GL_GOOGLE_include_directive : require
#include "us_shared.h"
layout(local_size_x_id = kSpecLocalSizeX) in;
#include "us_common.glsl"
layout(std430, set = 0, binding = 1) writeonly buffer Points { vec4 points[]; };

void main() {
  uint i = us_index();
  if (i == 0xFFFFFFFFu) return;
  uint E = P.elevation_samples;
  uint ke = us_div(i, E);
  uint e = i - ke * E;
  uint line = us_div(ke, P.phys_samples);
  uint k = ke - line * P.phys_samples;
  points[i] = vec4(us_sample_point(line, k, e), 0.0);
}
