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

void svx_rig_weights(uint owner_joint, vec3 p_mm, out uvec4 joints, out vec4 weights) {
  uint cj[6];
  float cw[6];
  uint n = 1u;
  cj[0] = owner_joint;
  cw[0] = 0.0;
  float others = 0.0;
  uvec4 info = svx_rig_joints[owner_joint].info;
  if (info.x != kRigNoJoint) {
    vec2 sf = svx_rig_zone(owner_joint, p_mm);
    cj[n] = info.x;
    cw[n] = (1.0 - sf.x) * sf.y;
    others += cw[n];
    n++;
  }
  uvec4 kids = svx_rig_joints[owner_joint].children;
  for (uint c = 0u; c < info.y; ++c) {
    uint k = kids[c];
    vec2 sf = svx_rig_zone(k, p_mm);
    cj[n] = k;
    cw[n] = sf.x * sf.y;
    others += cw[n];
    n++;
  }
  if (others > 1.0) {
    for (uint i = 1u; i < n; ++i) cw[i] /= others;
    cw[0] = 0.0;
  } else {
    cw[0] = 1.0 - others;
  }
  joints = uvec4(0u);
  weights = vec4(0.0);
  bool taken[6] = bool[6](false, false, false, false, false, false);
  float sum = 0.0;
  uint count = 0u;
  for (uint slot = 0u; slot < 4u; ++slot) {
    int best = -1;
    for (uint i = 0u; i < n; ++i) {
      if (!taken[i] && cw[i] > 0.0 && (best < 0 || cw[i] > cw[best])) best = int(i);
    }
    if (best < 0) break;
    taken[best] = true;
    joints[slot] = cj[best];
    weights[slot] = cw[best];
    sum += cw[best];
    count = slot + 1u;
  }
  for (uint i = 0u; i < count; ++i) weights[i] /= sum;
}

#endif
