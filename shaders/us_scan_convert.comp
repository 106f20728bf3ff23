#version 460
// Scan conversion: each image pixel mapped back to (line, display sample); the signal at baseband
// interpolated there (Catmull-Rom along the line, linear across lines), then detected (|.|), time-gain
// compensated at the pixel's depth, gained and log-compressed; black outside the fan.
// pixels[i] = gray | label << 8 | mask << 16. Interpolating the band-limited baseband signal, not the
// detected and log-compressed one (whose nulls are sharp), keeps speckle that moved by a fraction of a
// sample the same speckle.
#extension GL_GOOGLE_include_directive : require
#include "us_shared.h"
layout(local_size_x_id = kSpecLocalSizeX) in;
#include "us_common.glsl"
layout(std430, set = 0, binding = 1) readonly buffer Baseband { vec2 baseband[]; };
layout(std430, set = 0, binding = 2) readonly buffer Labels { uint line_labels[]; };
layout(std430, set = 0, binding = 3) writeonly buffer Pixels { uint pixels[]; };

vec2 at(uint l, int j) { return baseband[l * P.samples + uint(clamp(j, 0, int(P.samples) - 1))]; }

// Catmull-Rom along line l at samples j0 - 1 .. j0 + 2, fraction t past j0.
vec2 along(uint l, int j0, float t) {
  float t2 = t * t, t3 = t2 * t;
  return at(l, j0 - 1) * (-0.5 * t3 + t2 - 0.5 * t) + at(l, j0) * (1.5 * t3 - 2.5 * t2 + 1.0) +
         at(l, j0 + 1) * (-1.5 * t3 + 2.0 * t2 + 0.5 * t) + at(l, j0 + 2) * (0.5 * t3 - 0.5 * t2);
}

void main() {
  uint i = us_index();
  if (i == 0xFFFFFFFFu) return;
  uint y = us_div(i, P.image_width), x = i - y * P.image_width;
  float u = P.image_u0_mm + float(x) * P.mm_per_px;
  float v = P.image_v0_mm + float(y) * P.mm_per_px;
  float lc, depth;
  if (P.probe_type == kUsProbeLinear) {
    lc = (u - P.x0_mm) / P.dx_mm;
    depth = v;
  } else {
    float dv = v + P.radius_mm;
    depth = sqrt(u * u + dv * dv) - P.radius_mm;
    lc = (atan(u, dv) - P.angle0_rad) / P.dangle_rad;
  }
  float last_line = float(P.lines - 1u);
  if (!(lc >= 0.0 && lc <= last_line && depth >= 0.0 && depth <= P.depth_mm)) {
    pixels[i] = 0u;
    return;
  }
  float bc = clamp(depth / P.display_sample_mm - 0.5, 0.0, float(P.samples - 1u));
  uint l0 = min(uint(lc), P.lines - 2u), j0 = min(uint(bc), P.samples - 2u);
  float wl = lc - float(l0), wj = bc - float(j0);
  vec2 b = mix(along(l0, int(j0), wj), along(l0 + 1u, int(j0), wj), wl);
  float db = 20.0 * log(max(length(b), 1e-20)) / log(10.0) + P.gain_db + us_tgc_db(depth);
  float g = clamp(1.0 + db / P.dynamic_range_db, 0.0, 1.0);
  uint gray = uint(clamp(g, 0.0, 1.0) * 255.0 + 0.5);
  uint label = line_labels[uint(lc + 0.5) * P.samples + uint(bc + 0.5)];
  pixels[i] = gray | (label << 8u) | (255u << 16u);
}
