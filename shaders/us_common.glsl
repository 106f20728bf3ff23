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

#endif
