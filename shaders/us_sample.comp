#version 460
// Samples the body at the mapped (rest-space) points: label, acoustic properties and the rest-space
// scatterer field, averaged over the elevation samples. One invocation per kUsSampleChunk samples of a line.
// Specialization constant 1 (inline_points): the mapping is the identity, so the kernel computes the
// posed (= rest) points itself instead of reading them from the points buffer (saves a pass and its
// memory traffic; the result is bit-identical).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "sonovox_shared.h"
layout(local_size_x_id = kSpecLocalSizeX) in;
layout(constant_id = 1) const bool inline_points = false;
#include "us_common.glsl"
layout(std430, set = 0, binding = 1) readonly buffer NanoGrid { uint pnanovdb_buf_data[]; };
layout(std430, set = 0, binding = 2) readonly buffer Tissues { UsTissue tissues[]; };
layout(std430, set = 0, binding = 3) readonly buffer Points { vec4 points[]; };
layout(std430, set = 0, binding = 4) writeonly buffer Samples { UsSample samples[]; };
#include "nano_labels.glsl"

// PCG3D hash (Jarzynski & Olano 2020, "Hash Functions for GPU Rendering").
uvec3 pcg3d(uvec3 v) {
  v = v * 1664525u + 1013904223u;
  v.x += v.y * v.z; v.y += v.z * v.x; v.z += v.x * v.y;
  v ^= v >> 16u;
  v.x += v.y * v.z; v.y += v.z * v.x; v.z += v.x * v.y;
  return v;
}
float unit_float(uint h) { return (float(h >> 8u) + 0.5) * (1.0 / 16777216.0); }

// The scatterer of the rest-space lattice cell holding p: present with probability mu0, with a complex
// amplitude of independent uniform real and imaginary parts, E|a|^2 = 1. A pure function of (cell, seed):
// speckle is fixed to the tissue, and the same seed gives the same field. Uniform rather than Gaussian
// parts (no log/sin/cos per scatterer): the ~10^2 scatterers a resolution cell sums make the echo a
// circular complex Gaussian either way (central limit), hence a Rayleigh envelope (tested).
vec2 scatterer(vec3 p_mm, float mu0) {
  if (mu0 <= 0.0) return vec2(0.0);  // fluid, air: no hash to compute
  ivec3 cell = ivec3(floor(p_mm / P.scatter_cell_mm));
  uvec3 h = pcg3d(uvec3(cell) + P.seed * uvec3(0x9E3779B9u, 0x85EBCA6Bu, 0xC2B2AE35u));
  if (unit_float(h.z) >= mu0) return vec2(0.0);
  return (vec2(unit_float(h.x), unit_float(h.y)) - 0.5) * 2.4494897;  // sqrt(6): variance 1/2 per part
}

// One invocation per chunk of kUsSampleChunk consecutive physical samples of one line: walking them in
// order keeps the read accessor's leaf cache hot, so most label lookups skip the root-to-leaf traversal.
// Each sample is computed exactly as before (elevation samples summed in order).
const uint kChunk = kUsSampleChunk;

void main() {
  uint i = us_index();
  if (i == 0xFFFFFFFFu) return;
  uint chunks = (P.phys_samples + kChunk - 1u) / kChunk;
  uint line = us_div(i, chunks);
  uint k0 = (i - line * chunks) * kChunk;
  uint k1 = min(k0 + kChunk, P.phys_samples);
  uint E = P.elevation_samples;
  pnanovdb_readaccessor_t acc = svx_labels_accessor();
  vec3 origin, dir;
  us_line(line, origin, dir);
  for (uint k = k0; k < k1; ++k) {
    uint idx = line * P.phys_samples + k;
    vec3 p_line = origin + dir * ((float(k) + 0.5) * P.sample_mm);
    float z = 0.0, slow = 0.0, att = 0.0, z_first = 0.0, z_last = 0.0;
    vec2 sc = vec2(0.0);
    uint centre_label = 0u;
    for (uint e = 0u; e < E; ++e) {
      float elev = (float(e) - 0.5 * float(P.elevation_samples - 1u)) * P.elevation_step_mm;
      vec3 p = inline_points ? p_line + P.elevation.xyz * elev : points[idx * E + e].xyz;
      ivec3 ijk = ivec3(floor((p - P.volume_origin_mm.xyz) / P.volume_origin_mm.w + 0.5));
      uint label = svx_label_at(acc, ijk);
      UsTissue t = tissues[label];
      z += t.impedance_mrayl;
      slow += t.slowness_us_mm;
      att += t.attenuation_db_cm_mhz;
      sc += t.speckle_sigma * scatterer(p, t.speckle_density);
      if (e == 0u) z_first = t.impedance_mrayl;
      if (e == E - 1u) z_last = t.impedance_mrayl;
      if (e == E / 2u) centre_label = label;
    }
    float inv = 1.0 / float(E);
    UsSample s;
    s.impedance_mrayl = z * inv;
    s.slowness_us_mm = slow * inv;
    s.attenuation_db_cm_mhz = att * inv;
    s.impedance_elevation_gradient = E > 1u ? (z_last - z_first) / (float(E - 1u) * P.elevation_step_mm) : 0.0;
    // Elevation samples add incoherently: scale by 1/sqrt(E) so the speckle level does not depend on E.
    sc *= P.backscatter_gain * inversesqrt(float(E));
    s.scatter_re = sc.x;
    s.scatter_im = sc.y;
    s.label = centre_label;
    s.pad0 = 0u;
    samples[idx] = s;
  }
}
