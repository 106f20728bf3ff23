// Automatic blend weights from an owner joint and the joint geometry: the exact GLSL mirror of
// OwnershipField::weights_for_owner (engine/rig/weights.cpp, rig_internal::blend_weights).
//
// Contract
//   void svx_rig_weights(uint owner_joint, vec3 p_mm, out uvec4 joints, out vec4 weights)
//   - owner_joint: the joint that owns rest point p_mm, i.e. (ownership field value - 1) where the field
//     (OwnershipField::owners(), uploaded with make_nano_grid) is non-zero. Do not call it for value 0
//     (outside the body: no weights).
//   - p_mm: the REST-pose point (body world mm). For posed -> rest inversion, evaluate it at the current
//     rest estimate q, then blend the joint table's skinning (rest -> posed) or inverse_skinning matrices.
//   - joints/weights: up to 4 influences, largest first; weights >= 0 sum to 1; unused entries have
//     joint 0 and weight 0. Continuous (C1 along the bone) across an owner boundary at a joint.
//   Results agree with the C++ to float rounding (tests/rig/gpu_skin.cpp).
//
// Binding: the joint table is an array `svx_rig_joints` of RigJointGpu (sonovox_shared.h), filled by
// rig_joint_table() in sonovox/rig/weights.h (one entry per skeleton joint). Either
//   #define SVX_RIG_JOINT_BINDING 3          // (and optionally SVX_RIG_JOINT_SET, default 0)
//   #include "rig_weights.glsl"               // declares: readonly buffer SvxRigJoints { svx_rig_joints[] }
// or declare it yourself before the include and define SVX_RIG_JOINTS_DECLARED:
//   layout(std430, set = 0, binding = 7) readonly buffer MyJoints { RigJointGpu svx_rig_joints[]; };
//   #define SVX_RIG_JOINTS_DECLARED
//   #include "rig_weights.glsl"
// sonovox_shared.h must be included first.
#ifndef SVX_RIG_WEIGHTS_GLSL
#define SVX_RIG_WEIGHTS_GLSL
#extension GL_EXT_control_flow_attributes : enable

#ifndef SVX_RIG_JOINTS_DECLARED
#ifndef SVX_RIG_JOINT_BINDING
#error "rig_weights.glsl: define SVX_RIG_JOINT_BINDING (or declare svx_rig_joints and SVX_RIG_JOINTS_DECLARED)"
#endif
#ifndef SVX_RIG_JOINT_SET
#define SVX_RIG_JOINT_SET 0
#endif
layout(std430, set = SVX_RIG_JOINT_SET, binding = SVX_RIG_JOINT_BINDING) readonly buffer SvxRigJoints {
  RigJointGpu svx_rig_joints[];
};
#define SVX_RIG_JOINTS_DECLARED
#endif

float svx_rig_smooth_share(float x, float r) {
  float t = clamp((x + r) / (2.0 * r), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

float svx_rig_radial_keep(float rho, float e0, float e1) {
  float t = clamp((rho - e0) / (e1 - e0), 0.0, 1.0);
  return 1.0 - t * t * (3.0 - 2.0 * t);
}

// Child share (x) and radial factor (y) of joint k's blend zone at rest point p.
vec2 svx_rig_zone(uint k, vec3 p) {
  vec3 d = p - svx_rig_joints[k].head_radius.xyz;
  vec3 a = svx_rig_joints[k].axis.xyz;
  float t = dot(d, a);
  float rho = length(d - t * a);
  vec4 fade = svx_rig_joints[k].fade;
  return vec2(svx_rig_smooth_share(t, svx_rig_joints[k].head_radius.w),
              svx_rig_radial_keep(rho, fade.x, fade.y) * svx_rig_radial_keep(max(t, 0.0), fade.z, fade.w));
}

// Fixed slots (0 the owner, 1 the parent, 2-5 the children; an absent one weighs 0, which changes no sum)
// and constant loop bounds: once the loops unroll every array index is a constant, so CPU drivers keep the
// arrays in registers (a per-lane index into a local array becomes a scatter/gather on llvmpipe). Same
// results as the C++ (zeros add exactly; the first of equal weights wins, as there).
void svx_rig_weights(uint owner_joint, vec3 p_mm, out uvec4 joints, out vec4 weights) {
  uint cj[6];
  float cw[6];
  uvec4 info = svx_rig_joints[owner_joint].info;
  uvec4 kids = svx_rig_joints[owner_joint].children;
  cj[0] = owner_joint;
  cw[0] = 0.0;
  cj[1] = info.x;
  cw[1] = 0.0;
  for (uint c = 0u; c < 4u; ++c) {
    cj[2u + c] = kids[c];
    cw[2u + c] = 0.0;
  }
  // The zones (the owner's own, for the parent's share, then the children's): one svx_rig_zone per pass of
  // a loop that is not unrolled (one copy of its joint loads: llvmpipe compiles each per-lane buffer load
  // into a branch per lane and component), its result stored to the slot by constant indices.
  [[dont_unroll]] for (uint z = 0u; z < 5u; ++z) {
    bool used = z == 0u ? info.x != kRigNoJoint : z - 1u < info.y;
    if (!used) continue;
    vec2 sf = svx_rig_zone(z == 0u ? owner_joint : kids[max(z, 1u) - 1u], p_mm);
    float v = (z == 0u ? 1.0 - sf.x : sf.x) * sf.y;
    if (z == 0u) cw[1] = v;
    else if (z == 1u) cw[2] = v;
    else if (z == 2u) cw[3] = v;
    else if (z == 3u) cw[4] = v;
    else cw[5] = v;
  }
  float others = cw[1];
  for (uint c = 0u; c < 4u; ++c) others += cw[2u + c];
  if (others > 1.0) {
    for (uint i = 1u; i < 6u; ++i) cw[i] /= others;
    cw[0] = 0.0;
  } else {
    cw[0] = 1.0 - others;
  }
  // The four largest (first index wins ties), renormalised; a slot with none left keeps joint 0, weight 0.
  joints = uvec4(0u);
  weights = vec4(0.0);
  uint taken = 0u;
  float sum = 0.0;
  for (uint slot = 0u; slot < 4u; ++slot) {
    float bw = 0.0;
    uint bj = 0u, bbit = 0u;
    for (uint i = 0u; i < 6u; ++i) {
      if ((taken & (1u << i)) == 0u && cw[i] > bw) {
        bw = cw[i];
        bj = cj[i];
        bbit = 1u << i;
      }
    }
    taken |= bbit;
    joints[slot] = bj;
    weights[slot] = bw;
    sum += bw;
  }
  weights /= sum;
}

#endif
