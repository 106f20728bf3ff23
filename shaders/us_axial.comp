#version 460
// Axial PSF: each display sample convolved along its line with the analytic (complex) form of a
// Gaussian-modulated cosine at the centre frequency (taps precomputed, peak-normalised). The specular
// channel keeps the peak (a plane reflector of amplitude r gives |r|); the diffuse channel is scaled to
// unit energy so the speckle level does not depend on the pulse length.
#extension GL_GOOGLE_include_directive : require
#include "sonovox_shared.h"
layout(local_size_x_id = kSpecLocalSizeX) in;
#include "us_common.glsl"
layout(std430, set = 0, binding = 1) readonly buffer Taps { vec2 taps[]; };
layout(std430, set = 0, binding = 2) readonly buffer IqIn { vec4 iq_in[]; };
layout(std430, set = 0, binding = 3) writeonly buffer IqOut { vec4 iq_out[]; };

vec2 cmul(vec2 a, vec2 b) { return vec2(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x); }

void main() {
  uint i = us_index();
  if (i == 0xFFFFFFFFu) return;
  uint line = i / P.samples;
  int j = int(i % P.samples);
  int half_taps = int(P.axial_taps / 2u);
  uint base = line * P.samples;
  vec2 spec = vec2(0.0), diff = vec2(0.0);
  int t0 = max(-half_taps, j - int(P.samples) + 1);
  int t1 = min(half_taps, j);
  for (int t = t0; t <= t1; ++t) {
    vec4 v = iq_in[base + uint(j - t)];
    vec2 h = taps[uint(t + half_taps)];
    spec += cmul(v.xy, h);
    diff += cmul(v.zw, h);
  }
  iq_out[i] = vec4(spec, diff * P.axial_diffuse_scale);
}
