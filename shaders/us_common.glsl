// Shared by the ultrasound kernels (shaders/us_*.comp): the parameter block at binding 0, the push
// constants, and the scan-line geometry (the GPU twin of engine/ultrasound/probe.cpp's scan_line()).
#ifndef SONOVOX_US_COMMON_GLSL
#define SONOVOX_US_COMMON_GLSL

layout(std430, set = 0, binding = 0) readonly buffer Params { UsParams P; };
layout(push_constant, std430) uniform Push { UsPush pc; };

const float kUsPi = 3.14159265358979;

// The element this invocation works on, or ~0u past the end of the launch.
uint us_index() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  return i < pc.dispatch.count ? i : 0xFFFFFFFFu;
}

// q = n / d for n < 2^24 without a vector integer division (lavapipe scalarises those per lane):
// a float estimate, then exact integer corrections.
uint us_div(uint n, uint d) {
  uint q = uint((float(n) + 0.5) / float(d));
  if (q * d > n) --q;
  if ((q + 1u) * d <= n) ++q;
  return q;
}

// Start (on the probe face) and unit direction of scan line `line`, in posed-space mm.
void us_line(uint line, out vec3 origin, out vec3 dir) {
  vec3 b = P.beam.xyz, l = P.lateral.xyz;
  if (P.probe_type == kUsProbeLinear) {
    origin = P.position_mm.xyz + l * (P.x0_mm + float(line) * P.dx_mm);
    dir = b;
  } else {
    float th = P.angle0_rad + float(line) * P.dangle_rad;
    float s = sin(th), c = cos(th);
    dir = s * l + c * b;
    origin = P.position_mm.xyz + P.radius_mm * (s * l + (c - 1.0) * b);
  }
}

// Lateral distance between neighbouring lines at depth_mm along the lines.
float us_line_spacing_mm(float depth_mm) {
  if (P.probe_type == kUsProbeLinear) return P.dx_mm;
  return max(P.radius_mm + depth_mm, 1e-3) * P.dangle_rad;
}

// Posed-space point of physical sample k (centre at (k + 0.5) * sample_mm along the line) and
// elevation sample e (of elevation_samples, elevation_step_mm apart, centred on the image plane).
vec3 us_sample_point(uint line, uint k, uint e) {
  vec3 origin, dir;
  us_line(line, origin, dir);
  float elev = (float(e) - 0.5 * float(P.elevation_samples - 1u)) * P.elevation_step_mm;
  return origin + dir * ((float(k) + 0.5) * P.sample_mm) + P.elevation.xyz * elev;
}

float us_exp10(float x) { return exp(x * 2.302585093); }

// Time-gain compensation (dB) at display depth z_mm: the eight bands, linearly between band centres.
float us_tgc_band(int b) { return b < 4 ? P.tgc_db_lo[b] : P.tgc_db_hi[b - 4]; }
float us_tgc_db(float z_mm) {
  float x = z_mm / P.depth_mm * 8.0 - 0.5;
  int b0 = clamp(int(floor(x)), 0, 7);
  int b1 = min(b0 + 1, 7);
  float w = clamp(x - float(b0), 0.0, 1.0);
  return mix(us_tgc_band(b0), us_tgc_band(b1), w);
}

// The display samples' analytic signal carries the two-way carrier exp(i k z) (us_line.comp splat);
// exp(-i k z_j) at sample j's centre takes it to baseband. (cos, sin) of the phase reduced to one
// carrier period first, so float keeps its precision at any depth.
vec2 us_carrier_off(uint j) {
  float k = 4.0 * kUsPi * P.frequency_mhz / P.c0_mm_us;
  float period = 2.0 * kUsPi / k;
  float z = (float(j) + 0.5) * P.display_sample_mm;
  float t = -k * (z - floor(z / period) * period);
  return vec2(cos(t), sin(t));
}

#endif
