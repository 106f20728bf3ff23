// Bindings 0-5 and the exact posed -> rest inversion shared by rig_map.comp (per point) and
// rig_map_grid.comp (lattice nodes, and the points interpolation cannot take). The CPU reference is
// invert_point() in engine/rig/mapping.cpp. Include sonovox_shared.h first.
#ifndef SVX_RIG_MAP_COMMON_GLSL
#define SVX_RIG_MAP_COMMON_GLSL
#extension GL_EXT_control_flow_attributes : enable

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

// Not unrolled: one copy of the skinning-matrix load (llvmpipe turns every per-lane buffer load into a
// branch per lane and component, and the compile time of those branches grows faster than linearly).
mat4 blended(uvec4 joints, vec4 weights) {
  mat4 a = mat4(0.0);
  [[dont_unroll]] for (int i = 0; i < 4; ++i)
    if (weights[i] > 0.0) a += weights[i] * svx_rig_joints[joints[i]].skinning;
  return a;
}

// The blend at rest point q: its owner (-1 outside the body) and, when it or `fallback` names a joint (the
// owner first), that joint's weights, their blended skinning matrix and the breathing offset at q.
void rig_blend_at(vec3 q, int fallback, out int owner, out uvec4 j, out vec4 w, out mat4 a, out vec3 breath) {
  owner = owner_at(q);
  int wj = owner >= 0 ? owner : fallback;
  j = uvec4(0u);
  w = vec4(0.0);
  a = mat4(0.0);
  breath = vec3(0.0);
  if (wj >= 0) {
    svx_rig_weights(uint(wj), q, j, w);
    a = blended(j, w);
    breath = P.counts.w != 0u ? svx_breath_offset(P.breath, q) : vec3(0.0);
  }
}

// The forward map (rest -> posed) from a blend: the identity outside the body.
vec3 forward_of(vec3 q, int owner, mat4 a, vec3 breath) { return owner < 0 ? q : xform(a, q + breath); }

vec3 forward(vec3 q, out int owner) {
  uvec4 j;
  vec4 w;
  mat4 a;
  vec3 b;
  rig_blend_at(q, -1, owner, j, w, a, b);
  return forward_of(q, owner, a, b);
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

// map_inverse's steps. Those below kRigInvNoBlend evaluate the blend at one point first: the loop below has a
// single rig_blend_at call, so the ownership lookup, the weights and the skinning loads are compiled once
// (lavapipe inlines every call site; with one per use the shader took minutes to JIT on llvmpipe).
const uint kRigInvHint = 0u;        // the hinted bone's rigid start q0 (first fixed-point step)
const uint kRigInvCandidate = 1u;   // a candidate's start q0: its owner, then the first fixed-point step
const uint kRigInvFixedPoint = 2u;  // a further fixed-point step
const uint kRigInvResidual = 3u;    // forward map at the fixed point: the round-trip residual
const uint kRigInvNewtonStart = 4u; // forward map at Newton's start
const uint kRigInvJacobian = 5u;    // finite-difference column ncol
const uint kRigInvLineSearch = 6u;  // line-search point q + t step
const uint kRigInvForward = 7u;     // forward_only: F(p)
const uint kRigInvNoBlend = 8u;
const uint kRigInvCandidates = 8u;  // build the candidate list
const uint kRigInvCandidateResult = 9u;
const uint kRigInvNextCandidate = 10u;
const uint kRigInvNewtonCheck = 11u;
const uint kRigInvNewtonDone = 12u;
const uint kRigInvRound = 13u;
const uint kRigInvDone = 14u;

// The rest point, w = 1 inside the body, 0 outside. Same candidate order and passes as invert_point(),
// except that the bone accepted for the previous point of the chunk (`hint`) is tried first. An accepted
// point whose residual is above P.accept.y is polished by up to P.counts_colliders.z more Newton steps
// (InverseOptions::converge_voxels: where the pose crushes tissue, the inner side of a 90-degree hip, a
// quarter-voxel residual in posed space is most of a rest voxel). Written as a state machine (see
// kRigInvHint): fixed_point(), then damped Newton steps on F(q) - p with a finite-difference Jacobian (F(q)
// carried from the accepted line-search point to the next step), each blend evaluation one pass of the loop.
// forward_only: F(p) instead (w = 1). owner: the owner joint at the returned rest point (at p for
// forward_only), -1 where w = 0.
vec4 rig_map_point(vec3 p, bool forward_only, inout int hint, out int owner) {
  owner = -1;
  bool found = false;
  vec3 fq = vec3(0.0);  // the accepted point and its residual
  float fres = 0.0;
  // The hinted bone's fixed point, kept for the candidate loop (same start, same result).
  int hinted = -1;
  vec3 hint_q = vec3(0.0);
  float hint_res = 0.0;
  int hint_owner = -1;
  int fowner = -1, best_owner = -1;
  vec3 best = vec3(0.0);
  float best_res = 3.0e38;
  bool have = false;
  vec4 result = vec4(0.0);
  // candidates
  int cand[kRigMapMaxCandidates];
  uint n = 0u, c = 0u;
  bool outside_start = false;
  int jc = -1;
  vec3 cq = vec3(0.0);  // the candidate's result
  int cowner = -1;
  float cres = 0.0;
  // fixed point: from joint fp_cand's start, fp_it steps done
  int fp_cand = -1;
  uint fp_it = 0u;
  vec3 fp_q = vec3(0.0);
  bool fp_hint = false;
  // Newton
  uint round = 0u;
  bool polish = false;
  float r0 = 0.0, ntarget = 0.0;
  uint nsteps = 0u, nit = 0u;
  vec3 nq = vec3(0.0), nf0 = vec3(0.0), nstep = vec3(0.0);
  float nres = 0.0, nt = 1.0, h = 0.0;
  int nowner = -1;
  mat3 jac = mat3(0.0);
  int ncol = 0;
  // the next evaluation: at eq, weighed as joint efb outside the body (-1: forward map)
  vec3 eq = vec3(0.0);
  int efb = -1;
  int start_joint = hint;  // kRigInvHint and kRigInvCandidate: eq = its rigid inverse of p
  uint st = forward_only ? kRigInvForward : hint >= 0 ? kRigInvHint : kRigInvCandidates;
  if (forward_only) eq = p;
  float fp_tol = kRigMapFixedPointStepVoxels * P.field_origin_voxel.w;
  while (st != kRigInvDone) {
    if (st < kRigInvNoBlend) {
      if (st == kRigInvHint || st == kRigInvCandidate)
        eq = xform(svx_rig_joints[start_joint].inverse_skinning, p);
      int o;
      uvec4 j;
      vec4 w;
      mat4 a;
      vec3 br;
      rig_blend_at(eq, efb, o, j, w, a, br);
      bool fp_step = false;
      if (st == kRigInvHint) {
        if (o < 0) {
          st = kRigInvCandidates;
        } else {
          // Rigid region of the hinted bone, no breathing there: q0 is exact.
          bool breathing = P.counts.w != 0u && dot(br, vec3(1.0)) != 0.0;
          if (j.x == uint(hint) && w.x >= 1.0 && !breathing) {
            result = vec4(eq, 1.0);
            owner = o;
            st = kRigInvDone;
          } else {
            fp_hint = true;
            fp_cand = hint;
            fp_q = eq;
            fp_it = 0u;
            fp_step = P.counts.y > 0u;
            st = kRigInvResidual;
          }
        }
      } else if (st == kRigInvCandidate) {
        if (outside_start ? o >= 0 : (o < 0 || !(o == jc || is_relative(o, jc)))) {
          ++c;
          st = kRigInvNextCandidate;
        } else if (jc == hinted && !outside_start) {  // inside start: the hint's fixed point ran from this q0
          cq = hint_q;
          cowner = hint_owner;
          cres = hint_res;
          st = kRigInvCandidateResult;
        } else {
          fp_hint = false;
          fp_cand = jc;
          fp_q = eq;
          fp_it = 0u;
          fp_step = P.counts.y > 0u;
          st = kRigInvResidual;
        }
      } else if (st == kRigInvFixedPoint) {
        fp_step = true;
      } else if (st == kRigInvResidual) {
        float res = length(forward_of(eq, o, a, br) - p);
        if (fp_hint) {
          hint_q = fp_q;
          hint_res = res;
          hint_owner = o;
          hinted = hint;
          if (hint_owner >= 0 && hint_res <= P.accept.x) {
            found = true;
            fq = hint_q;
            fres = hint_res;
            fowner = hint_owner;
            st = kRigInvRound;
          } else {
            st = kRigInvCandidates;
          }
        } else {
          cq = fp_q;
          cowner = o;
          cres = res;
          st = kRigInvCandidateResult;
        }
      } else if (st == kRigInvNewtonStart) {
        nf0 = forward_of(eq, o, a, br);
        nowner = o;
        nit = 0u;
        st = kRigInvNewtonCheck;
      } else if (st == kRigInvJacobian) {
        vec3 col = (forward_of(eq, o, a, br) - nf0) / h;
        if (ncol == 0) jac[0] = col;
        else if (ncol == 1) jac[1] = col;
        else jac[2] = col;
        if (++ncol < 3) {
          st = kRigInvJacobian;
        } else if (!(abs(determinant(jac)) > 1.0e-9)) {
          st = kRigInvNewtonDone;
        } else {
          nstep = inverse(jac) * (p - nf0);
          nt = 1.0;
          st = kRigInvLineSearch;
        }
      } else if (st == kRigInvForward) {
        result = vec4(forward_of(eq, o, a, br), 1.0);
        owner = o;
        st = kRigInvDone;
      } else {  // kRigInvLineSearch
        vec3 fn = forward_of(eq, o, a, br);
        float rn = length(fn - p);
        if (rn < nres) {
          nq = eq;
          nf0 = fn;
          nres = rn;
          nowner = o;
          ++nit;
          st = kRigInvNewtonCheck;
        } else {
          nt *= 0.5;
          st = nt >= 1.0 / 16.0 ? kRigInvLineSearch : kRigInvNewtonDone;
        }
      }
      // q <- A(q)^-1 p - breath(q), from candidate fp_cand's inverse (outside the body q is weighed as if
      // the candidate owned it: its blend zones are defined everywhere)
      if (fp_step) {
        vec3 r = inverse(mat3(a)) * (p - a[3].xyz);
        vec3 next = r - br;
        float step = length(next - fp_q);
        fp_q = next;
        ++fp_it;
        st = (step < fp_tol || fp_it >= P.counts.y) ? kRigInvResidual : kRigInvFixedPoint;
      }
      if (st == kRigInvFixedPoint) efb = fp_cand;
      if (st == kRigInvResidual) efb = -1;
      if (st == kRigInvFixedPoint || st == kRigInvResidual) eq = fp_q;
      if (st == kRigInvLineSearch) eq = nq + nt * nstep;
    }
    if (st == kRigInvCandidates) {
      float score[kRigMapMaxCandidates];
      uint max_c = min(P.counts.z, kRigMapMaxCandidates);
      for (uint k = 0u; k < kRigMapMaxCandidates; ++k) {
        score[k] = 3.0e38;
        cand[k] = -1;
      }
      for (uint jj = 0u; jj < P.counts.x; ++jj) {
        vec4 hr = map_joints[2u * jj];
        if (hr.w <= 0.0) continue;
        float reach = hr.w + kRigMapReachMarginMm;
        float d = segment_distance(hr.xyz, map_joints[2u * jj + 1u].xyz, p);
        if (d > reach) continue;
        float sc = d / reach;
        // insertion into the sorted list of the best max_c (stable: equal scores keep joint order), by
        // swapping down the slots: constant indices, so the lists stay in registers on CPU drivers
        int cj = int(jj);
        for (uint k = 0u; k < kRigMapMaxCandidates; ++k) {
          if (k < max_c && sc < score[k]) {
            float ts = score[k];
            int tc = cand[k];
            score[k] = sc;
            cand[k] = cj;
            sc = ts;
            cj = tc;
          }
        }
      }
      n = 0u;
      for (uint k = 0u; k < kRigMapMaxCandidates; ++k) n += cand[k] >= 0 ? 1u : 0u;
      c = 0u;
      st = kRigInvNextCandidate;
    }
    if (st == kRigInvCandidateResult) {
      if (cowner < 0) {
        ++c;
        st = kRigInvNextCandidate;
      } else {
        if (!outside_start && cres < best_res) {
          best_res = cres;
          best = cq;
          best_owner = cowner;
          have = true;
        }
        if (cres <= P.accept.x) {
          hint = jc;
          found = true;
          fq = cq;
          fres = cres;
          fowner = cowner;
          st = kRigInvRound;
        } else {
          ++c;
          st = kRigInvNextCandidate;
        }
      }
    }
    // Starts inside the body (in the candidate's or a relative's voxels) first; when none lands in the
    // body and p lies in a bent joint's zone, the starts outside it (the outer side of a bend stretches
    // tissue away from where either bone's rigid inverse looks). Only the first kind feed Newton.
    if (st == kRigInvNextCandidate) {
      outside_start = c >= n;
      if (c >= 2u * n || (c == n && (have || !near_bend(p)))) {
        st = kRigInvRound;
      } else {
        jc = cand[outside_start ? c - n : c];
        start_joint = jc;
        efb = jc;
        st = kRigInvCandidate;
      }
    }
    if (st == kRigInvNewtonCheck) {
      if (nit < nsteps && nres > ntarget) {
        h = 0.25 * P.field_origin_voxel.w;
        ncol = 0;
        st = kRigInvJacobian;
      } else {
        st = kRigInvNewtonDone;
      }
    }
    if (st == kRigInvJacobian) {
      vec3 dq = vec3(0.0);
      dq[ncol] = h;
      eq = nq + dq;
      efb = -1;
    }
    if (st == kRigInvNewtonDone) {
      if (nowner >= 0 && nres < r0) {
        if (polish) {
          fq = nq;
          fres = nres;
          fowner = nowner;
        } else {
          best = nq;
          best_res = nres;
          best_owner = nowner;
        }
      }
      if (polish || best_res > P.accept.x) {
        st = kRigInvDone;
      } else {
        found = true;
        fq = best;
        fres = best_res;
        fowner = best_owner;
        ++round;
        st = round < 2u ? kRigInvRound : kRigInvDone;
      }
    }
    // Round 0: Newton from the best start when none was accepted (to P.accept.x), or the polish of the
    // accepted point; round 1: the polish of a point Newton made acceptable.
    if (st == kRigInvRound) {
      polish = found;
      if (polish ? !(fres > P.accept.y && P.counts_colliders.z > 0u) : !(have && P.counts_colliders.y > 0u)) {
        st = kRigInvDone;
      } else {
        nq = polish ? fq : best;
        r0 = polish ? fres : best_res;
        nres = r0;
        ntarget = polish ? P.accept.y : P.accept.x;
        nsteps = polish ? P.counts_colliders.z : P.counts_colliders.y;
        eq = nq;
        efb = -1;
        st = kRigInvNewtonStart;
      }
    }
    if (st == kRigInvDone && result.w == 0.0) {
      result = found ? vec4(fq, 1.0) : vec4(best, 0.0);
      owner = found ? fowner : -1;
    }
  }
  return result;
}

vec4 map_inverse(vec3 p, inout int hint) {
  int owner;
  return rig_map_point(p, false, hint, owner);
}

#endif
