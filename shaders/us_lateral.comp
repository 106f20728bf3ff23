#version 460
// Lateral PSF across lines (a Gaussian whose width follows the wavelength and depth, narrowest at the
// focus: a Gaussian beam), then envelope detection (|analytic signal|), TGC, gain and log compression.
// Specular: the whole beam, kernel normalised to unit sum (a plane reflector keeps its amplitude);
// diffuse: the beam less the speckle gather's lateral pre-filter, scaled (host-computed, for the
// pre-filtered input) so the speckle level does not depend on the beam width.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "us_shared.h"
layout(local_size_x_id = kSpecLocalSizeX) in;
#include "us_common.glsl"
layout(std430, set = 0, binding = 1) readonly buffer IqIn { vec4 iq_in[]; };
layout(std430, set = 0, binding = 2) writeonly buffer Envelope { float envelope[]; };
layout(std430, set = 0, binding = 3) writeonly buffer LogImage { float log_image[]; };
// Per display sample j, kUsLateralStride floats (shaders/us_shared.h, engine/ultrasound/params.cpp
// lateral_weights): specular and diffuse weights exp(-t^2 / 2 sigma_j^2) for t = 0..half, their halves,
// the diffuse scale and the diffuse kernel's sum of squares; computed once per scan.
layout(std430, set = 0, binding = 4) readonly buffer Weights { float weights[]; };

float tgc_band(int b) { return b < 4 ? P.tgc_db_lo[b] : P.tgc_db_hi[b - 4]; }

float tgc_db(float z_mm) {
  float x = z_mm / P.depth_mm * 8.0 - 0.5;
  int b0 = clamp(int(floor(x)), 0, 7);
  int b1 = min(b0 + 1, 7);
  float w = clamp(x - float(b0), 0.0, 1.0);
  return mix(tgc_band(b0), tgc_band(b1), w);
}

// One invocation per display sample j and kUsLateralRun neighbouring lines: each input line is read once
// for all of them. Each output sums its taps in the same order as a direct per-line loop (l ascending).
const uint kRun = kUsLateralRun;

void main() {
  uint i = us_index();
  if (i == 0xFFFFFFFFu) return;
  uint group = us_div(i, P.samples);
  uint j = i - group * P.samples;
  int first = int(group * kRun);
  int lines = int(P.lines);
  float z = (float(j) + 0.5) * P.display_sample_mm;
  uint wbase = j * kUsLateralStride;
  int spec_half = int(weights[wbase + kUsLateralSpecHalf]);
  int diff_half = int(weights[wbase + kUsLateralDiffuseHalf]);
  int half_width = max(spec_half, diff_half);
  vec2 spec[kRun], diff[kRun];
  float sw[kRun], sw2[kRun];
  [[unroll]] for (uint r = 0u; r < kRun; ++r) {
    spec[r] = vec2(0.0); diff[r] = vec2(0.0); sw[r] = 0.0; sw2[r] = 0.0;
  }
  int l0 = max(first - half_width, 0), l1 = min(first + int(kRun) - 1 + half_width, lines - 1);
  for (int l = l0; l <= l1; ++l) {
    vec4 v = iq_in[uint(l) * P.samples + j];
    [[unroll]] for (int r = 0; r < int(kRun); ++r) {
      int t = abs(l - (first + r));
      if (t <= spec_half) {
        float w = weights[wbase + uint(t)];
        spec[r] += w * v.xy;
        sw[r] += w;
      }
      if (t <= diff_half) {
        float w = weights[wbase + kUsLateralDiffuse + uint(t)];
        diff[r] += w * v.zw;
        sw2[r] += w * w;
      }
    }
  }
  // Near the first and last lines part of the diffuse kernel falls outside: scale up by the energy lost.
  float diff_scale = weights[wbase + kUsLateralDiffuseScale];
  float diff_energy = weights[wbase + kUsLateralDiffuseEnergy];
  float tgc = tgc_db(z);
  [[unroll]] for (int r = 0; r < int(kRun); ++r) {
    int line = first + r;
    if (line < lines) {
      uint o = uint(line) * P.samples + j;
      float env = length(spec[r] / sw[r] + diff[r] * (diff_scale * sqrt(diff_energy / sw2[r])));
      envelope[o] = env;
      float db = 20.0 * log(max(env, 1e-20)) / log(10.0) + P.gain_db + tgc;
      log_image[o] = clamp(1.0 + db / P.dynamic_range_db, 0.0, 1.0);
    }
  }
}
