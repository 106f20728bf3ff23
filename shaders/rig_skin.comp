#version 460
// GPU skinning of the rest-pose skin mesh (engine/rig/skinning_gpu.cpp), the twin of skin_cpu()
// (engine/rig/skinning_cpu.cpp): breathing in the rest frame, then linear blend (blended matrix, normals by
// its cofactor) or dual-quaternion skinning (antipodality fix against the largest influence; the non-rigid
// part S_j of each matrix is blended linearly and applied first). One invocation per vertex; 24 bytes in,
// 32 bytes out, the joint table (a few KiB) stays in cache.
#extension GL_GOOGLE_include_directive : require
#include "rig_shared.h"
#include "rig_breath.glsl"

layout(local_size_x_id = kSpecLocalSizeX) in;

layout(std430, set = 0, binding = kRigSkinBindingJoints) readonly buffer Joints { RigJointGpu joints[]; };
layout(std430, set = 0, binding = kRigSkinBindingRest) readonly buffer Rest { SkinRestVertexGpu rest[]; };
layout(std430, set = 0, binding = kRigSkinBindingPosed) writeonly buffer Posed { SkinVertexGpu posed[]; };

layout(push_constant, std430) uniform Push { RigSkinPush pc; };

vec3 unpack_oct(uint bits) {
  vec2 e = unpackSnorm2x16(bits);
  vec3 n = vec3(e.x, e.y, 1.0 - abs(e.x) - abs(e.y));
  float t = max(-n.z, 0.0);
  n.x += n.x >= 0.0 ? -t : t;
  n.y += n.y >= 0.0 ? -t : t;
  return normalize(n);
}

mat3 cofactor(mat3 a) { return mat3(cross(a[1], a[2]), cross(a[2], a[0]), cross(a[0], a[1])); }

vec3 quat_rotate(vec4 q, vec3 v) { return v + 2.0 * cross(q.xyz, cross(q.xyz, v) + q.w * v); }

void main() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (i >= pc.dispatch.count) return;
  SkinRestVertexGpu v = rest[i];
  vec3 q = vec3(v.px, v.py, v.pz);
  vec3 n = unpack_oct(v.normal_oct);
  uvec4 jt = uvec4(v.joints & 0xFFu, (v.joints >> 8) & 0xFFu, (v.joints >> 16) & 0xFFu, v.joints >> 24);
  vec4 w = unpackUnorm4x8(v.weights);
  vec3 b = q;
  if (pc.breath != 0u) {
    RigBreathGpu field = RigBreathGpu(pc.breath_params[0], pc.breath_params[1], pc.breath_params[2], pc.breath_params[3]);
    b += svx_breath_offset(field, q);
  }
  vec3 p_out;
  vec3 n_out;
  if (w.x <= 0.0) {  // no influences: the rest point (skin_cpu does the same)
    p_out = b;
    n_out = n;
  } else if (pc.method == kRigSkinLinearBlend) {
    mat4 m = w.x * joints[jt.x].skinning;
    if (w.y > 0.0) m += w.y * joints[jt.y].skinning;
    if (w.z > 0.0) m += w.z * joints[jt.z].skinning;
    if (w.w > 0.0) m += w.w * joints[jt.w].skinning;
    p_out = (m * vec4(b, 1.0)).xyz;
    n_out = normalize(cofactor(mat3(m)) * n);
  } else {
    vec4 pivot = joints[jt.x].dq_real;
    vec4 r = vec4(0.0), d = vec4(0.0);
    mat3 s = mat3(0.0);
    for (uint k = 0u; k < 4u; ++k) {
      if (w[k] <= 0.0) continue;
      vec4 rk = joints[jt[k]].dq_real;
      float wk = dot(rk, pivot) < 0.0 ? -w[k] : w[k];
      r += wk * rk;
      d += wk * joints[jt[k]].dq_dual;
      s += w[k] * mat3(joints[jt[k]].dq_scale);
    }
    float len = length(r);
    r /= len;
    d /= len;
    vec3 t = 2.0 * (r.w * d.xyz - d.w * r.xyz + cross(r.xyz, d.xyz));
    p_out = quat_rotate(r, s * b) + t;
    n_out = normalize(quat_rotate(r, normalize(cofactor(s) * n)));
  }
  posed[i].position_mm = vec4(p_out, 1.0);
  posed[i].normal = vec4(n_out, 0.0);
}
