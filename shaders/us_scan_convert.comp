#version 460
// Scan conversion: each image pixel mapped back to (line, display sample), the log image read bilinearly,
// black outside the fan. pixels[i] = gray | label << 8 | mask << 16.
#extension GL_GOOGLE_include_directive : require
#include "us_shared.h"
layout(local_size_x_id = kSpecLocalSizeX) in;
#include "us_common.glsl"
layout(std430, set = 0, binding = 1) readonly buffer LogImage { float log_image[]; };
layout(std430, set = 0, binding = 2) readonly buffer Labels { uint line_labels[]; };
layout(std430, set = 0, binding = 3) writeonly buffer Pixels { uint pixels[]; };

float at(uint l, uint j) { return log_image[l * P.samples + j]; }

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
  float g = mix(mix(at(l0, j0), at(l0, j0 + 1u), wj), mix(at(l0 + 1u, j0), at(l0 + 1u, j0 + 1u), wj), wl);
  uint gray = uint(clamp(g, 0.0, 1.0) * 255.0 + 0.5);
  uint label = line_labels[uint(lc + 0.5) * P.samples + uint(bc + 0.5)];
  pixels[i] = gray | (label << 8u) | (255u << 16u);
}
