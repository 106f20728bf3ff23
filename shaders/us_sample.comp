#version 460
// Samples the body at the mapped (rest-space) points: label, acoustic properties and the rest-space
// scatterer field, averaged over the elevation samples. One invocation per kUsSampleChunk samples of a line.
// Specialization constant 1 (inline_points): the mapping is the identity, so the kernel computes the
// posed (= rest) points itself instead of reading them from the points buffer (saves a pass and its
// memory traffic; the result is bit-identical).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "us_shared.h"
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

// Tissue-fixed speckle. Scatterers sit in a rest-space lattice, one candidate per cell of scatter_cell_mm:
// present with probability mu0 of the tissue it lies in, at a uniformly random place in its cell, with a
// complex amplitude of independent uniform parts (E|a|^2 = 1). All of it is a pure function of (cell,
// seed): the same tissue always holds the same scatterers. Each sample sums the scatterers around its
// rest-space point through a Gaussian pre-filter in the probe frame, with the carrier phase of each one's
// axial offset (exp(-i 4 pi a / lambda)): the result is a continuous function of the sample's position,
// resolved by the sample grid, so the image-space kernels that follow (us_axial, us_lateral) turn it
// into speckle that moves with the tissue by any amount, not only by whole sample spacings. Uniform
// amplitude parts (no log/sin/cos per scatterer): the many scatterers a resolution cell sums make the
// echo a circular complex Gaussian either way (central limit), hence a Rayleigh envelope (tested).
float unit16(uint h) { return (float(h & 0xFFFFu) + 0.5) * (1.0 / 65536.0); }

// (cos x, sin x) to ~1e-4 without llvmpipe's full-range sin and cos: x reduced to [-pi/2, pi/2] (and a
// sign), then odd/even polynomials (Taylor to x^9 / x^8; max error 4e-6 / 2.5e-5 on that range).
vec2 unit_phasor(float x) {
  float n = floor(x * (1.0 / kUsPi) + 0.5);
  float t = x - n * kUsPi;  // |t| <= pi / 2
  float sgn = (int(n) & 1) == 0 ? 1.0 : -1.0;
  float t2 = t * t;
  float s = t * (1.0 + t2 * (-1.0 / 6.0 + t2 * (1.0 / 120.0 + t2 * (-1.0 / 5040.0 + t2 * (1.0 / 362880.0)))));
  float c = 1.0 + t2 * (-0.5 + t2 * (1.0 / 24.0 + t2 * (-1.0 / 720.0 + t2 * (1.0 / 40320.0))));
  return sgn * vec2(c, s);
}

// The beam's lateral sigma at true depth z (engine/ultrasound/params.cpp lateral_sigma_mm) and the
// pre-filter's share of it (speckle_lateral_sigma_mm).
float speckle_lateral_sigma(float z) {
  float d = (z - P.focal_depth_mm) / P.rayleigh_range_mm;
  float beam = P.lateral_sigma0_mm * sqrt(1.0 + d * d);
  return max(min(P.speckle_lateral_lines * us_line_spacing_mm(max(z, 0.0)), P.speckle_lateral_cap * beam), 1e-3);
}

// The gathered diffuse echo at rest-space point c: axes b (beam), l (in-plane lateral), e (elevation);
// sigma = (axial, lateral, elevation) pre-filter sigmas; mu/sg per elevation sample (the tissue each
// scatterer takes is that of the elevation sample nearest to it); k2 = two-way wavenumber (rad/mm of
// display depth per mm of true offset).
const uint kMaxE = 8u;
vec2 gather(vec3 c, vec3 b, vec3 l, vec3 e, vec3 sigma, float mu[kMaxE], float sg[kMaxE], uint E, float k2) {
  float h = P.scatter_cell_mm;
  float R = P.speckle_reach_sigmas;
  vec3 ext = R * sqrt(sigma.x * sigma.x * b * b + sigma.y * sigma.y * l * l + sigma.z * sigma.z * e * e);
  ivec3 lo = ivec3(floor((c - ext) / h)), hi = ivec3(floor((c + ext) / h));
  vec3 inv = 1.0 / sigma;
  vec3 bi = b * inv.x, li = l * inv.y, ei = e * inv.z;  // offsets in sigmas
  float R2 = R * R;
  uvec3 seed = P.seed * uvec3(0x9E3779B9u, 0x85EBCA6Bu, 0xC2B2AE35u);
  float half_e = 0.5 * float(E - 1u);
  float e_step = 1.0 / P.elevation_step_mm;
  // A cell's points lie within +-half_q (per axis, in sigmas) of its centre's: cells whose whole box is
  // outside the cut ellipsoid are skipped before their hash.
  vec3 half_q = 0.5 * h * vec3(dot(abs(bi), vec3(1.0)), dot(abs(li), vec3(1.0)), dot(abs(ei), vec3(1.0)));
  vec2 acc = vec2(0.0);
  [[dont_unroll]] for (int z = lo.z; z <= hi.z; ++z) {
    [[dont_unroll]] for (int y = lo.y; y <= hi.y; ++y) {
      [[dont_unroll]] for (int x = lo.x; x <= hi.x; ++x) {
        vec3 dc = (vec3(x, y, z) + 0.5) * h - c;
        vec3 qc = max(abs(vec3(dot(dc, bi), dot(dc, li), dot(dc, ei))) - half_q, 0.0);
        if (dot(qc, qc) >= R2) continue;
        uvec3 r = pcg3d(uvec3(ivec3(x, y, z)) + seed);
        vec3 d = dc + (vec3(unit16(r.x >> 16u), unit16(r.y), unit16(r.y >> 16u)) - 0.5) * h;
        vec3 q = vec3(dot(d, bi), dot(d, li), dot(d, ei));
        float q2 = dot(q, q);
        if (q2 >= R2) continue;
        uint ie = uint(clamp(int(floor(q.z * sigma.z * e_step + half_e + 0.5)), 0, int(E) - 1));
        if (unit16(r.x) >= mu[ie]) continue;
        float w = (exp(-0.5 * q2) - P.speckle_cutoff) * sg[ie];
        vec2 rot = unit_phasor(-k2 * q.x * sigma.x);
        vec2 a = (vec2(unit16(r.z), unit16(r.z >> 16u)) - 0.5) * 2.4494897;  // sqrt(6): variance 1/2 per part
        acc += w * vec2(a.x * rot.x - a.y * rot.y, a.x * rot.y + a.y * rot.x);
      }
    }
  }
  return acc;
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
  // The line's in-plane lateral axis (perpendicular to it in the image plane).
  vec3 lat = normalize(cross(P.elevation.xyz, dir));
  float k2 = 4.0 * kUsPi * P.frequency_mhz / P.c0_mm_us;
  for (uint k = k0; k < k1; ++k) {
    uint idx = line * P.phys_samples + k;
    float depth = (float(k) + 0.5) * P.sample_mm;
    vec3 p_line = origin + dir * depth;
    float z = 0.0, slow = 0.0, att = 0.0, z_first = 0.0, z_last = 0.0;
    float mu[kMaxE], sg[kMaxE];
    float mu_max = 0.0;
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
      mu[e] = t.speckle_density;
      mu_max = max(mu_max, t.speckle_density);
      sg[e] = t.speckle_sigma;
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
    // The rest-space centre of the sample (the middle of its elevation samples).
    vec3 c = inline_points ? p_line : 0.5 * (points[idx * E + (E - 1u) / 2u].xyz + points[idx * E + E / 2u].xyz);
    // Pre-filter sigmas (Gaussian-equivalent), widened so the cut kernel has the Gaussian's FWHM.
    vec3 sigma = P.speckle_cut_scale * vec3(P.speckle_axial_sigma_mm, speckle_lateral_sigma(depth), P.speckle_elevation_sigma_mm);
    // Display-depth carrier: an offset of a mm of tissue at this speed shows as a * c0 / c mm.
    // Gel, fluid, air: no elevation sample holds scatterers, so every one would be rejected (exactly 0).
    vec2 sc = mu_max > 0.0 ? gather(c, dir, lat, P.elevation.xyz, sigma, mu, sg, E, k2 * s.slowness_us_mm * P.c0_mm_us)
                           : vec2(0.0);
    // Scaled so E|sc|^2 = mu0 sigma^2 gain^2 as for one scatterer per sample: the lattice holds 1/h^3
    // candidates per mm^3 and the pre-filter's integral of w^2 is speckle_window_energy sigma_a sigma_l sigma_e.
    float h = P.scatter_cell_mm;
    sc *= P.backscatter_gain * sqrt(h * h * h / (P.speckle_window_energy * sigma.x * sigma.y * sigma.z));
    s.scatter_re = sc.x;
    s.scatter_im = sc.y;
    s.label = centre_label;
    s.pad0 = 0u;
    samples[idx] = s;
  }
}
