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

vec3 gradient(ivec3 p, uint layer) {
  return vec3(float(inside(label_at(p.x + 1, p.y, p.z), layer)) - float(inside(label_at(p.x - 1, p.y, p.z), layer)),
              float(inside(label_at(p.x, p.y + 1, p.z), layer)) - float(inside(label_at(p.x, p.y - 1, p.z), layer)),
              float(inside(label_at(p.x, p.y, p.z + 1), layer)) - float(inside(label_at(p.x, p.y, p.z - 1), layer)));
}

// 27-voxel membership count around p (engine/mesh/mc_cpu.cpp smoothed_membership).
int smoothed(ivec3 p, uint layer) {
  int n = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) n += int(inside(label_at(p.x + dx, p.y + dy, p.z + dz), layer));
  return n;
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
            vec3 n = -(gradient(p, layer) + gradient(p + unit, layer));
            float len = length(n);
            n = len > 1e-6 ? n / len : vec3(unit) * (inside(l[0], layer) ? 1.0 : -1.0);
            if (v < kMcKeysPerBinding) keys[v] = slot_key(p, a, side);
            else keys1[v - kMcKeysPerBinding] = slot_key(p, a, side);
            McVertexGpu o;
            float t = crossing(smoothed(p, layer), smoothed(p + unit, layer));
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
