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

// A block of up to kBlock consecutive samples of a line shares one enumeration of the scatterer lattice:
// each lattice cell near the block is hashed once and its scatterer summed into every sample of the block
// whose cut pre-filter holds it (what each sample gets is exactly its own gather; only the work is shared).
// Per sample j: rest-space centre (relative to sample 0's), inverse lateral pre-filter sigma, two-way
// wavenumber, and per elevation sample the tissue's scatterer density and amplitude.
const uint kMaxE = 8u;
const uint kBlock = 64u;
vec3 g_d[kBlock];
float g_inv_lat[kBlock];
float g_k2[kBlock];
float g_mu[kBlock * kMaxE];
float g_sg[kBlock * kMaxE];
vec2 g_acc[kBlock];

// Gathers the block's n samples: axes b (beam), l (in-plane lateral), e (elevation); c0 = sample 0's
// rest-space centre; sa, se = axial and elevational pre-filter sigmas, sl_max the largest lateral one.
// A scatterer takes the tissue of the block's (sample, elevation sample) point nearest to it. The probe's
// posed axes measure rest-space offsets: where a pose turns the tissue the PSF turns with it (speckle
// stays on the tissue; a real beam would not turn, see docs/ARCHITECTURE.md "Speckle").
void gather_block(uint n, vec3 c0, vec3 b, vec3 l, vec3 e, float sa, float sl_max, float se, uint E) {
  float h = P.scatter_cell_mm;
  float R = P.speckle_reach_sigmas;
  float R2 = R * R;
  vec3 span = g_d[n - 1u];
  vec3 step = n > 1u ? span / float(n - 1u) : vec3(0.0);
  float step2 = dot(step, step);
  vec3 cm = c0 + 0.5 * span;
  // How far a sample lies off the straight segment (a mapped, posed line bends a little): slack for the
  // tests below, so that they stay conservative.
  float dev = 1e-4;
  for (uint j = 1u; j + 1u < n; ++j) dev = max(dev, length(g_d[j] - float(j) * step));
  // The block's support: every sample's cut ellipsoid and the segment between them.
  vec3 ext = R * sqrt(sa * sa * b * b + sl_max * sl_max * l * l + se * se * e * e) + 0.5 * abs(span) + dev;
  ivec3 lo = ivec3(floor((cm - ext) / h)), hi = ivec3(floor((cm + ext) / h));
  vec3 bi = b / sa, li = l / sl_max, ei = e / se;  // offsets in (the largest) sigmas
  vec3 half_q = 0.5 * h * vec3(dot(abs(bi), vec3(1.0)), dot(abs(li), vec3(1.0)), dot(abs(ei), vec3(1.0))) +
                abs(vec3(dot(0.5 * span, bi), dot(0.5 * span, li), dot(0.5 * span, ei))) +
                dev * vec3(1.0 / sa, 1.0 / sl_max, 1.0 / se);
  uvec3 seed = P.seed * uvec3(0x9E3779B9u, 0x85EBCA6Bu, 0xC2B2AE35u);
  float half_e = 0.5 * float(E - 1u);
  float e_step = 1.0 / P.elevation_step_mm;
  float inv_sa = 1.0 / sa, inv_se = 1.0 / se;
  float reach_a = R * sa + dev;
  float step_b = dot(step, b);
  // Cells are walked in rows along the axis r the support is longest in; each row only over the stretch
  // where its cell centres lie inside the support's box in the probe frame (|offset| <= R + half_q per
  // axis, in sigmas), which for an oblique line is a small part of the axis-aligned box.
  int r_ax = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
  int s_ax = r_ax == 0 ? 1 : 0, t_ax = r_ax == 2 ? 1 : 2;
  vec3 hb = R + half_q;
  vec3 ar = vec3(bi[r_ax], li[r_ax], ei[r_ax]);  // offset in sigmas per mm along r
  vec3 as_ = vec3(bi[s_ax], li[s_ax], ei[s_ax]), at = vec3(bi[t_ax], li[t_ax], ei[t_ax]);
  vec3 parallel = vec3(lessThan(abs(ar), vec3(1e-12)));  // 1 where the row runs parallel to a face pair
  vec3 inv_ar = 1.0 / mix(ar, vec3(1.0), parallel);  // (there base alone decides)
  [[dont_unroll]] for (int vt = lo[t_ax]; vt <= hi[t_ax]; ++vt) {
    [[dont_unroll]] for (int vs = lo[s_ax]; vs <= hi[s_ax]; ++vs) {
      vec3 base = ((float(vs) + 0.5) * h - cm[s_ax]) * as_ + ((float(vt) + 0.5) * h - cm[t_ax]) * at;
      if (any(greaterThan((abs(base) - hb) * parallel, vec3(0.0)))) continue;
      vec3 x0 = (-hb - base) * inv_ar, x1 = (hb - base) * inv_ar;
      vec3 xa = mix(min(x0, x1), vec3(-1e30), parallel), xb = mix(max(x0, x1), vec3(1e30), parallel);
      float xmin = cm[r_ax] + max(max(xa.x, xa.y), xa.z), xmax = cm[r_ax] + min(min(xb.x, xb.y), xb.z);
      int u0 = max(lo[r_ax], int(ceil(xmin / h - 0.5))), u1 = min(hi[r_ax], int(floor(xmax / h - 0.5)));
      [[dont_unroll]] for (int u = u0; u <= u1; ++u) {
        ivec3 ci;
        ci[r_ax] = u;
        ci[s_ax] = vs;
        ci[t_ax] = vt;
        vec3 cell = (vec3(ci) + 0.5) * h;
        vec3 dc = cell - cm;
        vec3 qc = max(abs(vec3(dot(dc, bi), dot(dc, li), dot(dc, ei))) - half_q, 0.0);
        if (dot(qc, qc) >= R2) continue;
        uvec3 r = pcg3d(uvec3(ci) + seed);
        vec3 d0 = (cell - c0) + (vec3(unit16(r.x >> 16u), unit16(r.y), unit16(r.y >> 16u)) - 0.5) * h;
        // Its tissue: the nearest sample's nearest elevation sample.
        uint jn = uint(clamp(int(floor((step2 > 0.0 ? dot(d0, step) / step2 : 0.0) + 0.5)), 0, int(n) - 1));
        uint ie = uint(clamp(int(floor(dot(d0 - g_d[jn], e) * e_step + half_e + 0.5)), 0, int(E) - 1));
        uint m = jn * kMaxE + ie;
        if (unit16(r.x) >= g_mu[m]) continue;
        float sg = g_sg[m];
        vec2 a = (vec2(unit16(r.z), unit16(r.z >> 16u)) - 0.5) * 2.4494897;  // sqrt(6): variance 1/2 per part
        // The samples whose axial reach can hold it, each tested exactly.
        int jlo = 0, jhi = int(n) - 1;
        if (abs(step_b) > 1e-6) {
          float tb = dot(d0, b);
          float u0 = (tb - reach_a) / step_b, u1 = (tb + reach_a) / step_b;
          jlo = max(int(ceil(min(u0, u1))), 0);
          jhi = min(int(floor(max(u0, u1))), int(n) - 1);
        }
        for (int j = jlo; j <= jhi; ++j) {
          vec3 d = d0 - g_d[j];
          float qa = dot(d, b);
          vec3 q = vec3(qa * inv_sa, dot(d, l) * g_inv_lat[j], dot(d, e) * inv_se);
          float q2 = dot(q, q);
          if (q2 >= R2) continue;
          float w = (exp(-0.5 * q2) - P.speckle_cutoff) * sg;
          vec2 rot = unit_phasor(-g_k2[j] * qa);
          g_acc[j] += w * vec2(a.x * rot.x - a.y * rot.y, a.x * rot.y + a.y * rot.x);
        }
      }
    }
  }
}

// The nearest voxel of a rest-space point.
ivec3 svx_voxel_of(vec3 p) { return ivec3(floor((p - P.volume_origin_mm.xyz) / P.volume_origin_mm.w + 0.5)); }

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
  vec3 c0 = vec3(0.0);
  // Blocks end at kBlock samples, at the chunk's end, and where the rest-space points jump (a posed line
  // crossing from one part to another, or leaving the body: outside points lie far away).
  const float jump = 4.0 * P.sample_mm;
  vec3 c_prev = vec3(0.0);
  // The previous sample's points and labels per elevation sample, for the sub-sample place of a label
  // change (us_line puts the interface's echo there, so it moves with the tissue, not in sample steps).
  vec3 prev_p[kMaxE];
  uint prev_label[kMaxE];
  for (uint e = 0u; e < E; ++e) {
    uint kp = k0 > 0u ? k0 - 1u : 0u;
    float elev = (float(e) - 0.5 * float(E - 1u)) * P.elevation_step_mm;
    prev_p[e] = inline_points ? origin + dir * ((float(kp) + 0.5) * P.sample_mm) + P.elevation.xyz * elev
                              : points[(line * P.phys_samples + kp) * E + e].xyz;
    prev_label[e] = svx_label_at(acc, svx_voxel_of(prev_p[e]));
  }
  for (uint kb = k0, n = 0u; kb < k1; kb += n) {
    n = min(kBlock, k1 - kb);
    float sl_max = 0.0, sa = 0.0, se = 0.0;
    bool any_scatter = false;
    for (uint j = 0u; j < n; ++j) {
      uint k = kb + j;
      uint idx = line * P.phys_samples + k;
      float depth = (float(k) + 0.5) * P.sample_mm;
      vec3 p_line = origin + dir * depth;
      float z = 0.0, slow = 0.0, att = 0.0, z_first = 0.0, z_last = 0.0;
      float mu_max = 0.0, edge_w = 0.0, edge_f = 0.0;
      uint centre_label = 0u;
      for (uint e = 0u; e < E; ++e) {
        float elev = (float(e) - 0.5 * float(P.elevation_samples - 1u)) * P.elevation_step_mm;
        vec3 p = inline_points ? p_line + P.elevation.xyz * elev : points[idx * E + e].xyz;
        uint label = svx_label_at(acc, svx_voxel_of(p));
        UsTissue t = tissues[label];
        if (label != prev_label[e]) {
          // Bisect the step from the previous sample's point (4 halvings: 1/16 of a sample).
          float w = abs(t.impedance_mrayl - tissues[prev_label[e]].impedance_mrayl);
          float f = 0.5;
          if (distance(p, prev_p[e]) <= jump) {
            float lo = 0.0, hi = 1.0;
            for (int it = 0; it < 4; ++it) {
              float mid = 0.5 * (lo + hi);
              if (svx_label_at(acc, svx_voxel_of(mix(prev_p[e], p, mid))) == prev_label[e]) lo = mid; else hi = mid;
            }
            f = 0.5 * (lo + hi);
          }
          edge_w += w;
          edge_f += w * f;
        }
        prev_label[e] = label;
        prev_p[e] = p;
        z += t.impedance_mrayl;
        slow += t.slowness_us_mm;
        att += t.attenuation_db_cm_mhz;
        g_mu[j * kMaxE + e] = t.speckle_density;
        g_sg[j * kMaxE + e] = t.speckle_sigma;
        mu_max = max(mu_max, t.speckle_density);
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
      s.scatter_re = 0.0;
      s.scatter_im = 0.0;
      s.label = centre_label;
      s.edge_frac = edge_w > 0.0 ? edge_f / edge_w : 0.5;
      samples[idx] = s;
      // The rest-space centre of the sample (the middle of its elevation samples).
      vec3 c = inline_points ? p_line : 0.5 * (points[idx * E + (E - 1u) / 2u].xyz + points[idx * E + E / 2u].xyz);
      if (j == 0u) c0 = c;
      if (j > 0u && distance(c, c_prev) > jump) {
        n = j;
        break;
      }
      c_prev = c;
      g_d[j] = c - c0;
      // Pre-filter sigmas (Gaussian-equivalent), widened so the cut kernel has the Gaussian's FWHM.
      vec3 sigma = P.speckle_cut_scale * vec3(P.speckle_axial_sigma_mm, speckle_lateral_sigma(depth), P.speckle_elevation_sigma_mm);
      sa = sigma.x;
      se = sigma.z;
      sl_max = max(sl_max, sigma.y);
      g_inv_lat[j] = 1.0 / sigma.y;
      // Display-depth carrier: an offset of a mm of tissue at this speed shows as a * c0 / c mm.
      g_k2[j] = k2 * s.slowness_us_mm * P.c0_mm_us;
      g_acc[j] = vec2(0.0);
      // Gel, fluid, air: no elevation sample holds scatterers, so every one would be rejected (exactly 0).
      any_scatter = any_scatter || mu_max > 0.0;
    }
    if (!any_scatter) continue;
    gather_block(n, c0, dir, lat, P.elevation.xyz, sa, sl_max, se, E);
    // Scaled so E|sc|^2 = mu0 sigma^2 gain^2 as for one scatterer per sample: the lattice holds 1/h^3
    // candidates per mm^3 and the pre-filter's integral of w^2 is speckle_window_energy sigma_a sigma_l sigma_e.
    float h = P.scatter_cell_mm;
    float norm = P.backscatter_gain * sqrt(h * h * h / (P.speckle_window_energy * sa * se));
    for (uint j = 0u; j < n; ++j) {
      uint idx = line * P.phys_samples + kb + j;
      vec2 sc = g_acc[j] * norm * sqrt(g_inv_lat[j]);
      samples[idx].scatter_re = sc.x;
      samples[idx].scatter_im = sc.y;
    }
  }
}
