#version 460
// Along each scan line (one invocation per line, a scan over depth): two-way frequency-dependent
// attenuation, specular echoes R at impedance steps falling off with the incidence angle (normal from
// the impedance field's gradient over the sample grid), transmission (1 - R) both ways, and time of
// flight with the true speeds, displayed at the scanner's 1540 m/s (range distortion).
// Output per display sample: iq = (specular re, im, diffuse re, im) and the tissue label shown there.
#extension GL_GOOGLE_include_directive : require
#include "us_shared.h"
layout(local_size_x_id = kSpecLocalSizeX) in;
#include "us_common.glsl"
layout(std430, set = 0, binding = 1) readonly buffer Samples { UsSample samples[]; };
layout(std430, set = 0, binding = 2) buffer Iq { vec4 iq[]; };
layout(std430, set = 0, binding = 3) writeonly buffer Labels { uint line_labels[]; };

// Impedance seen by the normal estimate: external air (label 0) counts as coupling gel.
float z_at(uint line, int k) {
  int kk = clamp(k, 0, int(P.phys_samples) - 1);
  UsSample s = samples[line * P.phys_samples + uint(kk)];
  return s.label == 0u ? P.gel_impedance_mrayl : s.impedance_mrayl;
}

// |cos| of the angle between the beam and the interface normal at sample k of `line`: the gradient of
// the impedance field, box-filtered over 2m+1 samples so a step gives the interface's true slope.
float incidence_cos(uint line, int k) {
  int m = int(P.gradient_half_window);
  float n = float(2 * m + 1);
  float g_axial = (z_at(line, k + m) - z_at(line, k - m - 1)) / (n * P.sample_mm);
  uint ln = line > 0u ? line - 1u : line;
  uint lp = min(line + 1u, P.lines - 1u);
  float lat = 0.0, elev = 0.0;
  for (int j = -m; j <= m; ++j) {
    lat += z_at(lp, k + j) - z_at(ln, k + j);
    int kk = clamp(k + j, 0, int(P.phys_samples) - 1);
    elev += samples[line * P.phys_samples + uint(kk)].impedance_elevation_gradient;
  }
  float spacing = us_line_spacing_mm((float(k) + 0.5) * P.sample_mm) * float(lp - ln);
  float g_lat = lp > ln ? lat / (n * spacing) : 0.0;
  float g_elev = elev / n;
  float g = length(vec3(g_axial, g_lat, g_elev));
  return g > 0.0 ? abs(g_axial) / g : 1.0;
}

// Adds echo `v` (spec.re, spec.im, diff.re, diff.im) from display depth z_mm to the two display samples
// around it (sample j's centre at (j + 0.5) * display_sample_mm), linear weights, each phase-shifted by
// the carrier over the distance to the sample: after the axial PSF the two halves add coherently into
// one pulse centred at z_mm (the carrier is not resolved by the display grid, so a plain split would
// interfere).
// The echoes of a line arrive in non-decreasing depth order, so each invocation keeps the two display
// samples they can still reach in registers (acc0 at bin jw, acc1 at bin jw + 1) and writes a bin once,
// when the window moves past it: no zero fill and no read-modify-write of iq. The terms of each bin are
// added in the same order as before.
vec2 cmul(vec2 a, vec2 b) { return vec2(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x); }
int jw = -1;
vec4 acc0 = vec4(0.0), acc1 = vec4(0.0);
void store_bin(uint base, int j, vec4 v) {
  if (j >= 0 && j < int(P.samples)) iq[base + uint(j)] = v;
}
// Moves the window so that it starts at bin j0 (>= jw), writing and zeroing the bins it leaves.
void advance(uint base, int j0) {
  if (j0 <= jw) return;
  store_bin(base, jw, acc0);
  if (j0 == jw + 1) {
    acc0 = acc1;
  } else {
    store_bin(base, jw + 1, acc1);
    for (int j = max(jw + 2, 0); j < min(j0, int(P.samples)); ++j) iq[base + uint(j)] = vec4(0.0);
    acc0 = vec4(0.0);
  }
  acc1 = vec4(0.0);
  jw = j0;
}
void splat(uint base, float z_mm, vec4 v) {
  float b = z_mm / P.display_sample_mm - 0.5;
  float f = floor(b);
  float w = b - f;
  int j0 = int(f);
  float k = 4.0 * kUsPi * P.frequency_mhz / P.c0_mm_us;  // two-way carrier wavenumber (rad/mm)
  advance(base, j0);
  for (int d = 0; d < 2; ++d) {
    int j = j0 + d;
    if (j < 0 || j >= int(P.samples)) continue;
    float theta = k * (float(d) - w) * P.display_sample_mm;  // z_j - z_mm
    vec2 rot = vec2(cos(theta), sin(theta)) * (d == 0 ? 1.0 - w : w);
    vec4 add = vec4(cmul(v.xy, rot), cmul(v.zw, rot));
    if (d == 0) acc0 += add; else acc1 += add;
  }
}

void main() {
  uint line = us_index();
  if (line == 0xFFFFFFFFu) return;
  uint out_base = line * P.samples;
  float zd = 0.0;          // display depth (mm at 1540 m/s) of the current sample's near edge
  float atten_db = 0.0;    // two-way attenuation so far
  float transmit = 1.0;    // two-way amplitude transmission through the interfaces so far
  float prev_z = P.gel_impedance_mrayl;
  bool gel = true;
  uint next_bin = 0u;      // first display sample whose label is not written yet
  float prev_seg = P.sample_mm;  // display length of the previous sample
  float z_end = P.depth_mm + 2.0 * P.display_sample_mm;
  for (uint k = 0u; k < P.phys_samples && zd < z_end; ++k) {
    UsSample s = samples[line * P.phys_samples + k];
    uint label = s.label;
    float seg;
    if (gel && label == 0u) {
      seg = P.sample_mm;  // coupling gel before the skin: no loss, no echo, speed c0
    } else {
      gel = false;
      seg = P.sample_mm * s.slowness_us_mm * P.c0_mm_us;
      float z = s.impedance_mrayl;
      if (abs(z - prev_z) > 1e-6 * (z + prev_z)) {
        float r = (z - prev_z) / (z + prev_z);  // pressure reflection coefficient; R = r^2
        float amp = r * pow(incidence_cos(line, int(k)), P.specular_exponent) * transmit * us_exp10(-atten_db / 20.0);
        // At the interface's place between the two samples' centres (us_sample's edge_frac), so that the
        // echo moves with the tissue by any amount.
        float at_z = zd - 0.5 * prev_seg + s.edge_frac * 0.5 * (prev_seg + seg);
        splat(out_base, max(at_z, 0.0), vec4(amp, 0.0, 0.0, 0.0));
        transmit *= 1.0 - r * r;  // (1 - R) of the intensity each way: (1 - R) of the amplitude two-way
      }
      // alpha [dB/cm/MHz] * f [MHz] * 2 * distance [cm], in two halves so the scatterer sits mid-sample.
      float half_db = s.attenuation_db_cm_mhz * P.frequency_mhz * P.sample_mm * 0.1;
      atten_db += half_db;
      vec2 sc = vec2(s.scatter_re, s.scatter_im) * (transmit * us_exp10(-atten_db / 20.0));
      splat(out_base, zd + 0.5 * seg, vec4(0.0, 0.0, sc));
      atten_db += half_db;
      prev_z = z;
    }
    float z_next = zd + seg;
    while (next_bin < P.samples && (float(next_bin) + 0.5) * P.display_sample_mm < z_next) {
      line_labels[out_base + next_bin] = gel ? 0u : label;
      ++next_bin;
    }
    zd = z_next;
    prev_seg = seg;
  }
  for (; next_bin < P.samples; ++next_bin) line_labels[out_base + next_bin] = 0u;
  advance(out_base, int(P.samples) + 2);  // writes the window and zeroes every bin after it
}
