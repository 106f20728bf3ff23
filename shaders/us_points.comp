#version 460
// Posed-space sample points: points[(line * phys_samples + k) * E + e] for physical sample k (centre at
// (k + 0.5) * sample_mm along the line) and elevation sample e across the slice thickness.
#extension GL_GOOGLE_include_directive : require
#include "sonovox_shared.h"
layout(local_size_x_id = kSpecLocalSizeX) in;
#include "us_common.glsl"
layout(std430, set = 0, binding = 1) writeonly buffer Points { vec4 points[]; };

void main() {
  uint i = us_index();
  if (i == 0xFFFFFFFFu) return;
  uint E = P.elevation_samples;
  uint e = i % E;
  uint k = (i / E) % P.phys_samples;
  uint line = i / (E * P.phys_samples);
  vec3 origin, dir;
  us_line(line, origin, dir);
  float elev = (float(e) - 0.5 * float(E - 1u)) * P.elevation_step_mm;
  points[i] = vec4(origin + dir * ((float(k) + 0.5) * P.sample_mm) + P.elevation.xyz * elev, 0.0);
}
