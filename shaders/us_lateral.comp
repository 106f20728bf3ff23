#version 460
// Lateral PSF across lines (a Gaussian whose width follows the wavelength and depth, narrowest at the
// focus: a Gaussian beam), then the envelope (|analytic signal|) and the signal at baseband (carrier
// removed), which the scan conversion interpolates before it detects, compensates and log-compresses.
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
layout(std430, set = 0, binding = 3) writeonly buffer Baseband { vec2 baseband[]; };
// Per display sample j, kUsLateralStride floats (shaders/us_shared.h, engine/ultrasound/params.cpp
// lateral_weights): specular and diffuse weights exp(-t^2 / 2 sigma_j^2) for t = 0..half, their halves,
// the diffuse scale and the diffuse kernel's sum of squares; computed once per scan.
layout(std430, set = 0, binding = 4) readonly buffer Weights { float weights[]; };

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
  vec2 off = us_carrier_off(j);
  [[unroll]] for (int r = 0; r < int(kRun); ++r) {
    int line = first + r;
    if (line < lines) {
      uint o = uint(line) * P.samples + j;
      vec2 a = spec[r] / sw[r] + diff[r] * (diff_scale * sqrt(diff_energy / sw2[r]));
      envelope[o] = length(a);
      baseband[o] = vec2(a.x * off.x - a.y * off.y, a.x * off.y + a.y * off.x);
    }
  }
}
