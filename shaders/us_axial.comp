#version 460
// Axial PSF: each display sample convolved along its line with the analytic (complex) form of a
// Gaussian-modulated cosine at the centre frequency (taps precomputed, peak-normalised). The specular
// channel keeps the peak (a plane reflector of amplitude r gives |r|) and gets the whole pulse; the
// diffuse channel, already pre-filtered by the speckle gather (us_sample), gets the rest of it, scaled
// so the speckle level does not depend on the pulse length.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "us_shared.h"
layout(local_size_x_id = kSpecLocalSizeX) in;
#include "us_common.glsl"
layout(std430, set = 0, binding = 1) readonly buffer Taps { vec4 taps[]; };  // specular xy, diffuse zw
layout(std430, set = 0, binding = 2) readonly buffer IqIn { vec4 iq_in[]; };
layout(std430, set = 0, binding = 3) writeonly buffer IqOut { vec4 iq_out[]; };

vec2 cmul(vec2 a, vec2 b) { return vec2(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x); }

// One invocation per kUsAxialRun consecutive display samples of a line: each input sample is read once
// for all of them (a sliding window). The terms of each output are summed in the same order as a direct
// per-sample convolution (tap t ascending, input sample j - t descending).
const uint kRun = kUsAxialRun;

void main() {
  uint i = us_index();
  if (i == 0xFFFFFFFFu) return;
  uint runs = (P.samples + kRun - 1u) / kRun;
  uint line = us_div(i, runs);
  int j0 = int((i - line * runs) * kRun);
  int half_taps = int(P.axial_taps / 2u);
  uint base = line * P.samples;
  vec2 spec[kRun], diff[kRun];
  [[unroll]] for (uint r = 0u; r < kRun; ++r) { spec[r] = vec2(0.0); diff[r] = vec2(0.0); }
  // Input sample s = j0 - half_taps + d, d from the last down to 0; output r uses it with tap
  // t = j0 + r - s, i.e. taps[r + 2 half_taps - d], for d in [r, r + 2 half_taps].
  for (int d = int(kRun) - 1 + 2 * half_taps; d >= 0; --d) {
    int s = j0 - half_taps + d;
    if (s < 0 || s >= int(P.samples)) continue;
    vec4 v = iq_in[base + uint(s)];
    [[unroll]] for (int r = 0; r < int(kRun); ++r) {
      int ti = r + 2 * half_taps - d;
      if (ti >= 0 && ti <= 2 * half_taps) {
        vec4 h = taps[uint(ti)];
        spec[r] += cmul(v.xy, h.xy);
        diff[r] += cmul(v.zw, h.zw);
      }
    }
  }
  [[unroll]] for (uint r = 0u; r < kRun; ++r) {
    uint j = uint(j0) + r;
    if (j < P.samples) iq_out[base + j] = vec4(spec[r], diff[r] * P.axial_diffuse_scale);
  }
}
