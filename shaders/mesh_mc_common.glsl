// Marching cubes over cube blocks: the GLSL mirror of engine/mesh/mc_cpu.cpp (the CPU reference).
// Buffers and helpers shared by mc_count.comp, mc_emit_vertices.comp and mc_emit_triangles.comp.
// (the including .comp enables GL_GOOGLE_include_directive)
#include "sonovox_shared.h"

layout(local_size_x_id = kSpecLocalSizeX) in;
// Vertex index where the keys move from binding kMcBindingKeys to kMcBindingKeys1 (kMcKeysPerBinding;
// tests lower it to exercise the split on small grids).
layout(constant_id = 1) const uint kKeysSplit = kMcKeysPerBinding;

layout(std430, set = 0, binding = kMcBindingNeighbors) readonly buffer Neighbors { uint neighbors[]; };
layout(std430, set = 0, binding = kMcBindingOwners) readonly buffer Owners { uint owners[]; };
layout(std430, set = 0, binding = kMcBindingLeaves0) readonly buffer Leaves0 { uint leaves0[]; };
layout(std430, set = 0, binding = kMcBindingLeaves1) readonly buffer Leaves1 { uint leaves1[]; };
layout(std430, set = 0, binding = kMcBindingTable) readonly buffer Table { uint table[]; };

layout(push_constant, std430) uniform Push { McPush pc; };

uint nb_entry[27];  // the current block's neighbour entries

void load_block(uint block) {
  for (uint k = 0u; k < 27u; ++k) nb_entry[k] = neighbors[block * 27u + k];
}

// Label at local voxel (x, y, z) in [-1, 9] of the loaded block.
uint label_at(int x, int y, int z) {
  int dx = x < 0 ? -1 : (x >= 8 ? 1 : 0);
  int dy = y < 0 ? -1 : (y >= 8 ? 1 : 0);
  int dz = z < 0 ? -1 : (z >= 8 ? 1 : 0);
  uint e = nb_entry[uint((dx + 1) + 3 * (dy + 1) + 9 * (dz + 1))];
  if ((e & kMcUniformBit) != 0u) return e & 0xffu;
  uint off = uint(((x & 7) << 6) | ((y & 7) << 3) | (z & 7));
  uint word = e < kMcLeavesPerBinding ? leaves0[e * 128u + (off >> 2)]
                                      : leaves1[(e - kMcLeavesPerBinding) * 128u + (off >> 2)];
  return (word >> ((off & 3u) * 8u)) & 0xffu;
}

bool wanted(uint label) { return ((table[kMcTableWanted + (label >> 5)] >> (label & 31u)) & 1u) != 0u; }

// Bit 0: a vertex for the start label's surface, bit 1: for the end label's (skin mode: bit 0 only).
uint edge_sides(uint l0, uint l1) {
  if (l0 == l1) return 0u;
  if (pc.skin != 0u) return ((l0 == 0u) != (l1 == 0u)) ? 1u : 0u;
  return uint(l0 != 0u && wanted(l0)) | (uint(l1 != 0u && wanted(l1)) << 1);
}

bool inside(uint label, uint layer) { return pc.skin != 0u ? label != 0u : label == layer; }

uint corners[8];
void load_corners(int x, int y, int z) {
  for (int i = 0; i < 8; ++i) corners[i] = label_at(x + (i & 1), y + ((i >> 1) & 1), z + ((i >> 2) & 1));
}

// Surfaces through the loaded cube, in the CPU's order: the skin, or each distinct wanted label in
// corner order. Returns the case of surface `s` and its layer, or case 0 when there are no more.
uint surface_case(uint s, out uint layer) {
  layer = 0u;
  if (pc.skin != 0u) {
    if (s != 0u) return 0u;
    uint m = 0u;
    for (int i = 0; i < 8; ++i) m |= uint(corners[i] != 0u) << i;
    return m == 255u ? 0u : m;
  }
  uint found = 0u;
  for (int i = 0; i < 8; ++i) {
    uint l = corners[i];
    if (l == 0u || !wanted(l)) continue;
    bool seen = false;
    for (int j = 0; j < i; ++j) seen = seen || corners[j] == l;
    if (seen) continue;
    uint m = 0u;
    for (int j = 0; j < 8; ++j) m |= uint(corners[j] == l) << j;
    if (m == 255u) continue;
    if (found == s) { layer = l; return m; }
    ++found;
  }
  return 0u;
}

ivec3 edge_origin(uint e) {
  int a = int(e >> 2), u = int(e & 1u), v = int((e >> 1) & 1u);
  return a == 0 ? ivec3(0, u, v) : (a == 1 ? ivec3(u, 0, v) : ivec3(u, v, 0));
}

ivec3 block_origin(uint block) {
  return 8 * ivec3(int(owners[block * 12u + 8u]), int(owners[block * 12u + 9u]), int(owners[block * 12u + 10u]));
}

uint slot_key(ivec3 p, uint axis, uint side) { return uint((p.z * 8 + p.y) * 8 + p.x) * 6u + axis * 2u + side; }
