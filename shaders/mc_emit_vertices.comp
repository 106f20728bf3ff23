#version 460
// Marching cubes, pass 3: each block's welded vertices (edge midpoints, membership-gradient normals)
// and their slot keys, in ascending key order at the block's offset.
#extension GL_GOOGLE_include_directive : require
#include "mesh_mc_common.glsl"

layout(std430, set = 0, binding = kMcBindingCubeMasks) readonly buffer CubeMasks { uint cube_masks[]; };
layout(std430, set = 0, binding = kMcBindingOffsets) readonly buffer Offsets { uint offsets[]; };
layout(std430, set = 0, binding = kMcBindingKeys) writeonly buffer Keys { uint keys[]; };
layout(std430, set = 0, binding = kMcBindingKeys1) writeonly buffer Keys1 { uint keys1[]; };
layout(std430, set = 0, binding = kMcBindingVertices) writeonly buffer Vertices { McVertexGpu vertices[]; };

// For the edge p -> p + A: the 27-voxel membership counts around both ends (smoothed_membership of
// engine/mesh/mc_cpu.cpp) and the sum of both ends' central-difference gradients, from one read of the
// 4 x 3 x 3 voxels around the edge (the two 27-voxel boxes overlap in 18).
void edge_fields(ivec3 p, uint a, uint layer, out int n0, out int n1, out vec3 grad) {
  ivec3 A = ivec3(a == 0u, a == 1u, a == 2u);
  ivec3 U = a == 0u ? ivec3(0, 1, 0) : ivec3(1, 0, 0);
  ivec3 V = a == 2u ? ivec3(0, 1, 0) : ivec3(0, 0, 1);
  n0 = 0;
  n1 = 0;
  float gA = 0.0, gU = 0.0, gV = 0.0;
  for (int i = -1; i <= 2; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) {
        ivec3 q = p + i * A + j * U + k * V;
        int m = int(inside(label_at(q.x, q.y, q.z), layer));
        if (i <= 1) n0 += m;
        if (i >= 0) n1 += m;
        if (m == 0) continue;
        // Along A: (i=1 - i=-1) at p plus (i=2 - i=0) at p + A; across: both ends (i = 0, 1).
        if (j == 0 && k == 0) gA += i >= 1 ? 1.0 : -1.0;
        if (k == 0 && j != 0 && (i == 0 || i == 1)) gU += float(j);
        if (j == 0 && k != 0 && (i == 0 || i == 1)) gV += float(k);
      }
  grad = gA * vec3(A) + gU * vec3(U) + gV * vec3(V);
}

// edge_crossing() of engine/mesh/mc_cpu.cpp: the 1/2 level of the box-filtered membership.
float crossing(int n0, int n1) {
  if (n0 == n1) return 0.5;
  return clamp((13.5 - float(n0)) / float(n1 - n0), kMcMinCrossing, 1.0 - kMcMinCrossing);
}

void main() {
  uint i = pc.dispatch.base + gl_GlobalInvocationID.x;
  if (i >= pc.dispatch.count) return;
  uint block = pc.first_block + i;
  load_block(block);
  uint v = offsets[block * 2u];
  for (uint w = 0u; w < 16u; ++w) {
    uint bits = cube_masks[block * 32u + 16u + w];
    while (bits != 0u) {  // cubes owning vertices, ascending: keys stay sorted
        uint c = w * 32u + uint(findLSB(bits));
        bits &= bits - 1u;
        int x = int(c & 7u), y = int((c >> 3) & 7u), z = int(c >> 6);
        uint c0 = label_at(x, y, z);
        for (uint a = 0u; a < 3u; ++a) {
          ivec3 unit = ivec3(a == 0u, a == 1u, a == 2u);
          uint l[2] = uint[2](c0, label_at(x + unit.x, y + unit.y, z + unit.z));
          uint sides = edge_sides(l[0], l[1]);
          for (uint side = 0u; side < 2u; ++side) {
            if (((sides >> side) & 1u) == 0u) continue;
            uint layer = pc.skin != 0u ? 0u : l[side];
            ivec3 p = ivec3(x, y, z);
            int n0, n1;
            vec3 grad;
            edge_fields(p, a, layer, n0, n1, grad);
            vec3 n = -grad;
            float len = length(n);
            n = len > 1e-6 ? n / len : vec3(unit) * (inside(l[0], layer) ? 1.0 : -1.0);
            if (v < kKeysSplit) keys[v] = slot_key(p, a, side);
            else keys1[v - kKeysSplit] = slot_key(p, a, side);
            McVertexGpu o;
            float t = crossing(n0, n1);
            vec3 ijk = vec3(block_origin(block) + p) + t * vec3(unit);
            vec3 pos = pc.origin_voxel.xyz + pc.origin_voxel.w * ijk;
            o.px = pos.x; o.py = pos.y; o.pz = pos.z;
            o.nx = n.x; o.ny = n.y; o.nz = n.z;
            o.layer = layer;
            o.pad0 = 0u;
            vertices[v - pc.vertex_offset] = o;
            ++v;
          }
        }
      }
  }
}
