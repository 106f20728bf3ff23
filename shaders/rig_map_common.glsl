// Bindings 0-5 and the exact posed -> rest inversion shared by rig_map.comp (per point) and
// rig_map_grid.comp (lattice nodes, and the points interpolation cannot take). The CPU reference is
// invert_point() in engine/rig/mapping.cpp. Include sonovox_shared.h first.
#ifndef SVX_RIG_MAP_COMMON_GLSL
#define SVX_RIG_MAP_COMMON_GLSL

layout(std430, binding = 0) buffer Points { vec4 points[]; };
layout(std430, binding = 1) readonly buffer NanoGrid { uint pnanovdb_buf_data[]; };  // owners: joint + 1
layout(std430, binding = 2) readonly buffer Joints { RigJointGpu svx_rig_joints[]; };
layout(std430, binding = 3) readonly buffer MapJoints { vec4 map_joints[]; };  // (head, reach), (tail, bend radius)
layout(std430, binding = 4) readonly buffer Colliders { vec4 colliders[]; };
layout(std430, binding = 5) readonly buffer Params { RigMapParams P; };

#include "nano_labels.glsl"
#define SVX_RIG_JOINTS_DECLARED
#include "rig_weights.glsl"
#include "rig_breath.glsl"

pnanovdb_readaccessor_t acc;

// Owner joint at q (nearest voxel), -1 outside the body.
int owner_at(vec3 q) {
  vec3 f = (q - P.field_origin_voxel.xyz) / P.field_origin_voxel.w;
  if (any(greaterThan(abs(f), vec3(1.0e6)))) return -1;
  uint v = svx_label_at(acc, ivec3(floor(f + 0.5)));
  return v == 0u ? -1 : int(v) - 1;
}

vec3 xform(mat4 m, vec3 p) { return (m * vec4(p, 1.0)).xyz; }

mat4 blended(uvec4 joints, vec4 weights) {
  mat4 a = mat4(0.0);
  for (int i = 0; i < 4; ++i)
    if (weights[i] > 0.0) a += weights[i] * svx_rig_joints[joints[i]].skinning;
  return a;
}

vec3 forward(vec3 q, out int owner) {
  owner = owner_at(q);
  if (owner < 0) return q;
  uvec4 j;
  vec4 w;
  svx_rig_weights(uint(owner), q, j, w);
  vec3 b = q + (P.counts.w != 0u ? svx_breath_offset(P.breath, q) : vec3(0.0));
  return xform(blended(j, w), b);
}

bool is_relative(int a, int b) {
  return svx_rig_joints[a].info.x == uint(b) || svx_rig_joints[b].info.x == uint(a);
}

float segment_distance(vec3 a, vec3 b, vec3 p) {
  vec3 ab = b - a;
  float len2 = dot(ab, ab);
  float t = len2 > 0.0 ? clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return length(p - (a + t * ab));
}

// p lies within a bent joint's zone around its posed head (MapJoint::bend_radius_mm).
bool near_bend(vec3 p) {
  for (uint j = 0u; j < P.counts.x; ++j) {
    float r = map_joints[2u * j + 1u].w;
    if (r > 0.0 && length(p - map_joints[2u * j].xyz) < r) return true;
  }
  return false;
}

// q <- A(q)^-1 p - breath(q), from a candidate bone's inverse. Outside the body, q is weighed as if the
// candidate owned it (its blend zones are defined everywhere).
vec3 fixed_point(int candidate, vec3 p, vec3 q) {
  for (uint it = 0u; it < P.counts.y; ++it) {
    int o = owner_at(q);
    uvec4 j;
    vec4 w;
    svx_rig_weights(o >= 0 ? uint(o) : uint(candidate), q, j, w);
    mat4 a = blended(j, w);
    vec3 r = inverse(mat3(a)) * (p - a[3].xyz);
    vec3 next = r - (P.counts.w != 0u ? svx_breath_offset(P.breath, q) : vec3(0.0));
    float step = length(next - q);
    q = next;
    if (step < kRigMapFixedPointStepVoxels * P.field_origin_voxel.w) break;
  }
  return q;
}

// Damped Newton steps on F(q) - p (finite-difference Jacobian); returns the residual. F(q) is carried from
// the accepted line-search point to the next step.
float newton(vec3 p, inout vec3 q, float res, float target, uint steps) {
  int owner;
  vec3 f0 = forward(q, owner);
  for (uint it = 0u; it < steps && res > target; ++it) {
    float h = 0.25 * P.field_origin_voxel.w;
    mat3 jac;
    for (int c = 0; c < 3; ++c) {
      vec3 dq = vec3(0.0);
      dq[c] = h;
      jac[c] = (forward(q + dq, owner) - f0) / h;
    }
    if (!(abs(determinant(jac)) > 1.0e-9)) break;
    vec3 step = inverse(jac) * (p - f0);
    bool improved = false;
    for (float t = 1.0; t >= 1.0 / 16.0; t *= 0.5) {
      vec3 qn = q + t * step;
      vec3 fn = forward(qn, owner);
      float rn = length(fn - p);
      if (rn < res) {
        q = qn;
        f0 = fn;
        res = rn;
        improved = true;
        break;
      }
    }
    if (!improved) break;
  }
  return res;
}

// The rest point, w = 1 inside the body, 0 outside. Same candidate order and passes as invert_point(),
// except that the bone accepted for the previous point of the chunk (`hint`) is tried first. An accepted
// point whose residual is above P.accept.y is polished by up to P.counts_colliders.z more Newton steps
// (InverseOptions::converge_voxels: where the pose crushes tissue, the inner side of a 90-degree hip, a
// quarter-voxel residual in posed space is most of a rest voxel). Newton has one call site (lavapipe
// inlines each).
vec4 map_inverse(vec3 p, inout int hint) {
  bool found = false;
  vec3 fq = vec3(0.0);  // the accepted point and its residual
  float fres = 0.0;
  // The hinted bone's fixed point, kept for the candidate loop (same start, same result).
  int hinted = -1;
  vec3 hint_q = vec3(0.0);
  float hint_res = 0.0;
  int hint_owner = -1;
  if (hint >= 0) {
    vec3 q0 = xform(svx_rig_joints[hint].inverse_skinning, p);
    int o = owner_at(q0);
    if (o >= 0) {
      uvec4 j;
      vec4 w;
      svx_rig_weights(uint(o), q0, j, w);
      // Rigid region of the hinted bone, no breathing there: q0 is exact.
      bool breathing = P.counts.w != 0u && dot(svx_breath_offset(P.breath, q0), vec3(1.0)) != 0.0;
      if (j.x == uint(hint) && w.x >= 1.0 && !breathing) return vec4(q0, 1.0);
      hint_q = fixed_point(hint, p, q0);
      hint_res = length(forward(hint_q, hint_owner) - p);
      hinted = hint;
      if (hint_owner >= 0 && hint_res <= P.accept.x) {
        found = true;
        fq = hint_q;
        fres = hint_res;
      }
    }
  }
  vec3 best = vec3(0.0);
  float best_res = 3.0e38;
  bool have = false;
  if (!found) {
    float score[kRigMapMaxCandidates];
    int cand[kRigMapMaxCandidates];
    uint max_c = min(P.counts.z, kRigMapMaxCandidates);
    for (uint k = 0u; k < kRigMapMaxCandidates; ++k) {
      score[k] = 3.0e38;
      cand[k] = -1;
    }
    for (uint j = 0u; j < P.counts.x; ++j) {
      vec4 hr = map_joints[2u * j];
      if (hr.w <= 0.0) continue;
      float reach = hr.w + kRigMapReachMarginMm;
      float d = segment_distance(hr.xyz, map_joints[2u * j + 1u].xyz, p);
      if (d > reach) continue;
      float s = d / reach;
      // insertion into the sorted list of the best max_c (stable: equal scores keep joint order), by
      // swapping down the slots: constant indices, so the lists stay in registers on CPU drivers
      int cj = int(j);
      for (uint k = 0u; k < kRigMapMaxCandidates; ++k) {
        if (k < max_c && s < score[k]) {
          float ts = score[k];
          int tc = cand[k];
          score[k] = s;
          cand[k] = cj;
          s = ts;
          cj = tc;
        }
      }
    }
    uint n = 0u;
    for (uint k = 0u; k < kRigMapMaxCandidates; ++k) n += cand[k] >= 0 ? 1u : 0u;
    // Starts inside the body (in the candidate's or a relative's voxels) first; when none lands in the
    // body and p lies in a bent joint's zone, the starts outside it (the outer side of a bend stretches
    // tissue away from where either bone's rigid inverse looks). Only the first kind feed Newton.
    for (uint c = 0u; c < 2u * n; ++c) {
      bool outside_start = c >= n;
      if (c == n && (have || !near_bend(p))) break;
      int jc = cand[outside_start ? c - n : c];
      vec3 q0 = xform(svx_rig_joints[jc].inverse_skinning, p);
      int o0 = owner_at(q0);
      if (outside_start ? o0 >= 0 : (o0 < 0 || !(o0 == jc || is_relative(o0, jc)))) continue;
      vec3 q;
      int owner;
      float res;
      if (jc == hinted && !outside_start) {  // inside start: the hint's fixed point ran from this q0
        q = hint_q;
        owner = hint_owner;
        res = hint_res;
      } else {
        q = fixed_point(jc, p, q0);
        res = length(forward(q, owner) - p);
      }
      if (owner < 0) continue;
      if (!outside_start && res < best_res) {
        best_res = res;
        best = q;
        have = true;
      }
      if (res <= P.accept.x) {
        hint = jc;
        found = true;
        fq = q;
        fres = res;
        break;
      }
    }
  }
  // Round 0: Newton from the best start when none was accepted (to P.accept.x), or the polish of the
  // accepted point; round 1: the polish of a point Newton made acceptable.
  for (uint round = 0u; round < 2u; ++round) {
    bool polish = found;
    if (polish ? !(fres > P.accept.y && P.counts_colliders.z > 0u) : !(have && P.counts_colliders.y > 0u)) break;
    vec3 q = polish ? fq : best;
    float r0 = polish ? fres : best_res;
    float res = newton(p, q, r0, polish ? P.accept.y : P.accept.x, polish ? P.counts_colliders.z : P.counts_colliders.y);
    int owner;
    forward(q, owner);
    if (owner >= 0 && res < r0) {
      if (polish) {
        fq = q;
        fres = res;
      } else {
        best = q;
        best_res = res;
      }
    }
    if (polish) break;
    if (best_res > P.accept.x) break;
    found = true;
    fq = best;
    fres = best_res;
  }
  return found ? vec4(fq, 1.0) : vec4(best, 0.0);
}

#endif
