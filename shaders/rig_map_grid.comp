#version 460
// Posed -> rest inverse mapping of a lattice of points, in place (RigPointMapping::record_grid,
// engine/rig/mapping_gpu.cpp). Same result contract as rig_map.comp's kRigMapInverse: rest xyz with w = 1,
// or kRigMapOutside with w = 0 for points that map outside the body. Three passes (pc.dims.w):
//   nodes   the exact inversion (rig_map_common.glsl) at every stride-th point per axis
//   cells   a cell (the box between 2 x 2 x 2 nodes) is
//             kRigCellInside when its corners are inside the body with related owners, no cell edge is
//                            stretched (|dq| <= 2 |dp| + 1 voxel) and the rest point interpolated at the
//                            cell's middle point maps forward to within half the accepted residual;
//             kRigCellAir    when every corner and the middle point map outside the body;
//             kRigCellExact  otherwise (a skin, a joint's fold, a bone boundary runs through it)
//   points  Inside: trilinear interpolation of the corners; Air: outside; Exact: the exact inversion,
//           starting from the corner's owner bone. Corners: one owner joint or a joint and its parent or
//           children (the blend weights are continuous across owner boundaries).
#extension GL_GOOGLE_include_directive : require
#include "rig_shared.h"
layout(local_size_x_id = kSpecLocalSizeX) in;

layout(push_constant, std430) uniform Push { RigMapGridPush pc; };
#include "rig_map_common.glsl"
layout(std430, binding = 6) buffer Nodes { vec4 nodes[]; };  // rest xyz, w = owner joint + 1 (0: outside)
layout(std430, binding = 7) buffer Cells { uint cells[]; };

uint point_index(uvec3 x) { return x.x + pc.dims.x * (x.y + pc.dims.y * x.z); }
uint node_index(uvec3 a) { return a.x + pc.nodes.x * (a.y + pc.nodes.y * a.z); }
uvec3 node_point(uvec3 a) { return min(a * pc.stride.xyz, pc.dims.xyz - 1u); }
uvec3 cell_dims() { return max(pc.nodes.xyz, uvec3(2u)) - 1u; }
uvec3 unflatten(uint i, uvec3 d) { return uvec3(i % d.x, (i / d.x) % d.y, i / (d.x * d.y)); }
uvec3 corner_node(uvec3 cell, uint k) {
  uvec3 hi = min(cell + 1u, pc.nodes.xyz - 1u);
  return uvec3((k & 1u) != 0u ? hi.x : cell.x, (k & 2u) != 0u ? hi.y : cell.y, (k & 4u) != 0u ? hi.z : cell.z);
}
// Interpolation weights of point x inside `cell` (0 along an axis with a single node).
vec3 cell_t(uvec3 cell, uvec3 x) {
  uvec3 x0 = node_point(cell), x1 = node_point(min(cell + 1u, pc.nodes.xyz - 1u));
  vec3 span = vec3(x1 - x0);
  return mix(vec3(0.0), vec3(x - x0) / max(span, vec3(1.0)), greaterThan(x1, x0));
}
vec3 trilinear(vec4 c[8], vec3 t) {
  vec3 a = mix(mix(c[0].xyz, c[1].xyz, t.x), mix(c[2].xyz, c[3].xyz, t.x), t.y);
  vec3 b = mix(mix(c[4].xyz, c[5].xyz, t.x), mix(c[6].xyz, c[7].xyz, t.x), t.y);
  return mix(a, b, t.z);
}

// Cells pass: the cell's flag, or the one mapping of a point that decides it (need): kCellInvert, the exact
// inversion of the middle point pm (kRigCellAir or kRigCellExact), or kCellForward, the forward map of the
// rest point q interpolated at the middle point (kRigCellInside or kRigCellExact).
const uint kCellInvert = 1u, kCellForward = 2u;
uint classify(uint c, out vec3 pm, out vec3 q, out uint need) {
  need = 0u;
  q = vec3(0.0);
  uvec3 cell = unflatten(c, cell_dims());
  vec4 corner[8];
  vec3 cp[8];
  int owner = int(nodes[node_index(cell)].w) - 1;
  bool all_out = true, same = true;
  [[dont_unroll]] for (uint k = 0u; k < 8u; ++k) {  // one copy of the loads (see rig_map_common.glsl)
    uvec3 a = corner_node(cell, k);
    corner[k] = nodes[node_index(a)];
    cp[k] = points[point_index(node_point(a))].xyz;
    int o = int(corner[k].w) - 1;
    all_out = all_out && o < 0;
    same = same && o >= 0 && owner >= 0 && (o == owner || is_relative(o, owner));
  }
  uvec3 mid = (node_point(cell) + node_point(min(cell + 1u, pc.nodes.xyz - 1u))) / 2u;
  pm = points[point_index(mid)].xyz;
  if (all_out) {
    need = kCellInvert;
    return kRigCellAir;
  }
  if (!same || owner < 0) return kRigCellExact;
  float voxel = P.field_origin_voxel.w;
  for (uint k = 0u; k < 8u; ++k) {
    for (uint bit = 1u; bit < 8u; bit <<= 1u) {
      if ((k & bit) == 0u) continue;
      uint j = k & ~bit;
      if (length(corner[k].xyz - corner[j].xyz) > 2.0 * length(cp[k] - cp[j]) + voxel) return kRigCellExact;
    }
  }
  q = trilinear(corner, cell_t(cell, mid));
  need = kCellForward;
  return kRigCellExact;
}

// One element of a pass; every pass funnels its exact inversions and forward maps through the single
// rig_map_point call below (lavapipe inlines every call site, and the inversion is most of the shader's code).
void main() {
  uint e = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (e >= pc.dispatch.count) return;
  acc = svx_labels_accessor();
  uint pass = pc.dims.w;
  // points pass: kRigMapChunk consecutive points (in memory order); nodes and cells passes: one element
  uint total = pc.dims.x * pc.dims.y * pc.dims.z;
  uint i = pass == kRigGridPassPoints ? e * kRigMapChunk : 0u;
  uint last = pass == kRigGridPassPoints ? min(i + kRigMapChunk, total) : 1u;
  uvec3 cdims = cell_dims();
  uint loaded = 0xffffffffu;
  vec4 corner[8];
  uint flag = kRigCellExact;
  int hint = -1;
  // points pass: x follows i incrementally (integer division is scalar on CPU drivers), cells by a float
  // multiply (exact: x + 0.5 is far from a multiple of the stride)
  uvec3 x = pass == kRigGridPassPoints ? unflatten(i, pc.dims.xyz) : uvec3(0u);
  vec3 inv_stride = 1.0 / vec3(pc.stride.xyz);
  for (; i < last; ++i) {
    vec3 p;
    vec4 r = vec4(0.0);
    bool need = true, forward_only = false;
    vec3 pm = vec3(0.0);
    uint cell_need = 0u;
    if (pass == kRigGridPassNodes) {
      p = points[point_index(node_point(unflatten(e, pc.nodes.xyz)))].xyz;
    } else if (pass == kRigGridPassCells) {
      vec3 q;
      flag = classify(e, pm, q, cell_need);
      need = cell_need != 0u;
      forward_only = cell_need == kCellForward;
      p = forward_only ? q : pm;
    } else {
      uvec3 cell = min(uvec3((vec3(x) + 0.5) * inv_stride), cdims - 1u);
      uint c = cell.x + cdims.x * (cell.y + cdims.y * cell.z);
      if (c != loaded) {
        loaded = c;
        flag = cells[c];
        [[dont_unroll]] for (uint k = 0u; k < 8u; ++k) corner[k] = nodes[node_index(corner_node(cell, k))];
        if (hint < 0) hint = int(corner[0].w) - 1;
      }
      need = flag == kRigCellExact;
      if (flag == kRigCellInside) r = vec4(trilinear(corner, cell_t(cell, x)), 1.0);
      if (need) p = points[i].xyz;
    }
    int o = -1;  // the owner at r (at p's forward map: at p)
    if (need) r = rig_map_point(p, forward_only, hint, o);
    if (pass == kRigGridPassNodes) {
      nodes[e] = vec4(r.xyz, float(o + 1));
    } else if (pass == kRigGridPassCells) {
      if (cell_need == kCellInvert) flag = r.w > 0.0 ? kRigCellExact : kRigCellAir;
      // the forward map of the interpolated rest point within half the accepted residual
      if (cell_need == kCellForward)
        flag = (o >= 0 && length(r.xyz - pm) <= 0.5 * P.accept.x) ? kRigCellInside : kRigCellExact;
      cells[e] = flag;
    } else {
      points[i] = r.w == 0.0 ? vec4(vec3(kRigMapOutside), 0.0) : r;
      if (++x.x == pc.dims.x) {
        x.x = 0u;
        if (++x.y == pc.dims.y) {
          x.y = 0u;
          ++x.z;
        }
      }
    }
  }
}
