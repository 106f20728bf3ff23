#version 460
// Posed -> rest mapping of sample points, in place (RigPointMapping, engine/rig/mapping_gpu.cpp). The CPU
// reference is engine/rig/mapping.cpp; the methods and their selection rules are the same:
//   kRigMapSphere  the posed bone sphere that contains p most deeply (|p - c| / r smallest)
//   kRigMapHull    the posed bone hull that contains p most deeply (largest min plane distance)
//   kRigMapInverse fixed-point inversion of the blended deformation with the ownership field's weights
// Points that map outside the body are written as kRigMapOutside (far outside every grid), w = 0.
#extension GL_GOOGLE_include_directive : require
#include "rig_shared.h"
layout(local_size_x_id = kSpecLocalSizeX) in;
layout(constant_id = 1) const uint kMode = 2u;

layout(push_constant, std430) uniform Push { RigMapPush pc; };
#include "rig_map_common.glsl"

// Seed's methods: colliders hold, for spheres, (posed centre, radius) + (joint, 0, 0, 0) per sphere; for
// hulls a header (centre, bound radius) + (joint, first plane, plane count, 0) per hull, then the planes.
vec4 map_collider(vec3 p) {
  int joint = -1;
  if (kMode == kRigMapSphere) {
    float best = 3.0e38;
    for (uint s = 0u; s < P.counts_colliders.x; ++s) {
      vec4 cr = colliders[2u * s];
      float rel = length(p - cr.xyz) / cr.w;
      if (rel <= 1.0 && rel < best) {
        best = rel;
        joint = int(colliders[2u * s + 1u].x);
      }
    }
  } else {
    float best = -3.0e38;
    for (uint h = 0u; h < P.counts_colliders.x; ++h) {
      vec4 cb = colliders[2u * h];
      if (length(p - cb.xyz) > cb.w) continue;
      vec4 info = colliders[2u * h + 1u];
      uint first = uint(info.y), count = uint(info.z);
      float depth = 3.0e38;
      for (uint k = 0u; k < count; ++k) {
        vec4 pl = colliders[first + k];
        depth = min(depth, pl.w - dot(pl.xyz, p));
        if (depth < 0.0) break;
      }
      if (depth >= 0.0 && depth > best) {
        best = depth;
        joint = int(info.x);
      }
    }
  }
  if (joint < 0) return vec4(vec3(kRigMapOutside), 0.0);
  vec3 q = xform(svx_rig_joints[joint].inverse_skinning, p);
  return vec4(q, owner_at(q) >= 0 ? 1.0 : 0.0);
}

void main() {
  uint chunk = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (chunk >= pc.dispatch.count) return;
  acc = svx_labels_accessor();
  int hint = -1;
  uint first = chunk * kRigMapChunk;
  uint last = min(first + kRigMapChunk, pc.point_count);
  for (uint i = first; i < last; ++i) {
    vec3 p = points[i].xyz;
    vec4 r = kMode == kRigMapInverse ? map_inverse(p, hint) : map_collider(p);
    // Inverse: a point with no accepted preimage is outside the body. Colliders: the containing bone's
    // inverse (w = 0 when that lands outside the body: it reads air there anyway).
    points[i] = (kMode == kRigMapInverse && r.w == 0.0) ? vec4(vec3(kRigMapOutside), 0.0) : r;
  }
}
