// Marching cubes, pass 3 (after the scan), included by mc_emit.comp (outputs through storage-buffer
// bindings) and mc_emit_bda.comp (#define SVX_MC_EMIT_BDA: through buffer device addresses, which
// lavapipe writes without a bounds check per store: 10-15 % off the pass). The pass: each pair's welded vertices (on the 1/2 level of the
// box-filtered membership, membership-gradient normals) and its triangles, whose corners' indices are
// ranks in the owning pair's row masks (mesh_mc_rows.glsl), counted from the first vertex of the layer.
//
// kMcEmitPairsPerGroup pairs a workgroup (fewer, larger workgroups: lavapipe pays per workgroup), an
// invocation per y: the workgroup loads the pair's 11 x 11 rows into shared
// memory once; invocation y walks the rows (x, y), x = 0..7, keeping the 4 x 4 rows around its row
// (x - 1 .. x + 2, y - 1 .. y + 2) in registers, and writes at the row's offsets from the count pass, so
// neighbouring invocations write neighbouring memory. Triangle corners are ranked in the masks of the
// four rows a row's cubes reach (from registers, the halo rows included) and, where cube z = 7 has a
// surface, of the four rows of the block above (read once a row).
#include "mesh_mc_rows.glsl"

layout(std430, set = 0, binding = kMcBindingRowMasks0) readonly buffer RowMasks0 { uint row_masks0[]; };
layout(std430, set = 0, binding = kMcBindingRowMasks1) readonly buffer RowMasks1 { uint row_masks1[]; };
layout(std430, set = 0, binding = kMcBindingPrefix) readonly buffer Prefix { uint prefix[]; };
layout(std430, set = 0, binding = kMcBindingTrianglePrefix) readonly buffer TrianglePrefix { uint triangle_prefix[]; };
layout(std430, set = 0, binding = kMcBindingOffsets) readonly buffer Offsets { uint offsets[]; };
layout(std430, set = 0, binding = kMcBindingBlockPairs) readonly buffer BlockPairs { uint block_pairs[]; };
layout(std430, set = 0, binding = kMcBindingPairEntries) readonly buffer PairEntries { uint pair_entries[]; };
layout(std430, set = 0, binding = kMcBindingLayerBase) readonly buffer LayerBase { uint layer_base[]; };
#ifdef SVX_MC_EMIT_BDA
// Outputs at pc.outputs: positions (xy) and normals (zw) of the chunk's first bound vertex, and
// pc.triangles.xy: its first bound triangle (the addresses of what the bindings would bind).
layout(buffer_reference, std430, buffer_reference_align = 4) writeonly buffer SvxFloats { float v[]; };
layout(buffer_reference, std430, buffer_reference_align = 4) writeonly buffer SvxUints { uint v[]; };
void write_vertex(uint at, vec3 pos, vec3 n) {
  SvxFloats p = SvxFloats(pc.outputs.xy), q = SvxFloats(pc.outputs.zw);
  p.v[at] = pos.x; p.v[at + 1u] = pos.y; p.v[at + 2u] = pos.z;
  q.v[at] = n.x; q.v[at + 1u] = n.y; q.v[at + 2u] = n.z;
}
void write_index(uint at, uint index) { SvxUints(pc.triangles.xy).v[at] = index; }
#else
layout(std430, set = 0, binding = kMcBindingPositions) writeonly buffer Positions { float positions[]; };
layout(std430, set = 0, binding = kMcBindingNormals) writeonly buffer Normals { float normals[]; };
layout(std430, set = 0, binding = kMcBindingTriangles) writeonly buffer Triangles { uint triangles[]; };
void write_vertex(uint at, vec3 pos, vec3 n) {
  positions[at] = pos.x; positions[at + 1u] = pos.y; positions[at + 2u] = pos.z;
  normals[at] = n.x; normals[at + 1u] = n.y; normals[at + 2u] = n.z;
}
void write_index(uint at, uint index) { triangles[at] = index; }
#endif

// The pair of block `block` for `label` (skin: pair = block). Every vertex a triangle names has one.
uint pair_of(uint block, uint label) {
  if (kSkin != 0u) return block;
  uint k = block_pairs[block], end = block_pairs[block + 1u];
  while (k + 1u < end && (pair_entries[k] >> 24u) != label) ++k;
  return pair_entries[k] & 0xffffffu;
}

uint row_mask(uint pair, uint r) {
  return pair < kMaskSplit ? row_masks0[pair * 64u + r] : row_masks1[(pair - kMaskSplit) * 64u + r];
}
uint half_word(uint w, uint r) { return (w >> ((r & 1u) * 16u)) & 0xffffu; }

shared uint block_rows[kMcEmitPairsPerGroup * 121];
shared uint nb_pair[kMcEmitPairsPerGroup * 8];
shared uint nb_first[kMcEmitPairsPerGroup * 8];  // offsets[nb_pair * 2]: the neighbour pairs' first vertices
// R[i][j]: row (x - 1 + i, y - 1 + j) as load_row() gives it (bit Z + 1 = voxel Z).
uint R[4][4];
int voxel(uint r, int z) { return int((r >> uint(z + 1)) & 1u); }

// Body voxels among the 27 around the voxel z of row (x - 1 + i0 + 1, y - 1 + j0 + 1).
int box(int i0, int j0, int z) {
  int n = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) n += bitCount((R[i0 + i][j0 + j] >> uint(z)) & 7u);
  return n;
}

// Row (x - 1 + i + (a == 0), y - 1 + j + (a == 1)) of the window: row (i, j) around the far end of an
// edge along axis a (i, j in 0..2).
uint far_row(uint a, int i, int j) { return a == 0u ? R[i + 1][j] : (a == 1u ? R[i][j + 1] : R[i][j]); }

// Central difference of the membership at voxel z of row (x - 1 + i, y - 1 + j).
ivec3 gradient(int i, int j, int z) {
  return ivec3(voxel(R[i + 1][j], z) - voxel(R[i - 1][j], z), voxel(R[i][j + 1], z) - voxel(R[i][j - 1], z),
               voxel(R[i][j], z + 1) - voxel(R[i][j], z - 1));
}

void main() {
  uint e = pc.dispatch.base + gl_GlobalInvocationID.x;
  // The last workgroup may be partly past the chunk's pairs: its idle lanes still meet the barrier.
  const bool in_chunk = e < pc.dispatch.count;
  const uint pair = pc.first + min(e, pc.dispatch.count - 1u) / kMcEmitLanes, block = pair_block(pair),
             label = pair_label(pair);
  const int y = int(e % kMcEmitLanes);
  const uint rb = (gl_LocalInvocationID.x / kMcEmitLanes) * 121u, nbb = (gl_LocalInvocationID.x / kMcEmitLanes) * 8u;
  if (in_chunk) {
    for (int k = y; k < 121; k += int(kMcEmitLanes)) block_rows[rb + k] = load_row(block, k / 11 - 1, k % 11 - 1, label);
    if (y >= 1) {  // the neighbours' pairs once per pair, not once per corner (kMcEmitLanes == 8)
      uint ob = owners[block * 12u + uint(y)];
      uint p = ob == 0xffffffffu ? 0u : pair_of(ob, label);
      nb_pair[nbb + y] = p;
      nb_first[nbb + y] = offsets[p * 2u];
    }
  }
  barrier();
  if (!in_chunk) return;
  const ivec3 origin = block_origin(block);
  const uint base = layer_base[label], v0 = offsets[pair * 2u], t0 = offsets[pair * 2u + 1u];
  for (int j = 0; j < 4; ++j)
    for (int i = 1; i < 4; ++i) R[i][j] = block_rows[rb + (i - 1) * 11 + y + j];
  for (int x = 0; x < 8; ++x) {
    for (int j = 0; j < 4; ++j) {  // slide the window to x - 1 .. x + 2
      R[0][j] = R[1][j];
      R[1][j] = R[2][j];
      R[2][j] = R[3][j];
      R[3][j] = block_rows[rb + (x + 3) * 11 + y + j];
    }
    const uint row = uint(x * 8 + y);
    const uint r00 = R[1][1] >> 1u, r10 = R[2][1] >> 1u, r01 = R[1][2] >> 1u, r11 = R[2][2] >> 1u;
    uint mask = slot_mask(r00, r10, r01);
    uint v = v0 + half_word(prefix[pair * 32u + (row >> 1u)], row);
    while (mask != 0u) {  // vertices in slot order: the ranks the triangles' corners count
      uint bit = uint(findLSB(mask));
      mask &= mask - 1u;
      uint a = bit >> 3u;
      int z = int(bit & 7u);
      ivec3 unit = ivec3(a == 0u, a == 1u, a == 2u);
      // The edge's far end: its box and gradient from the rows selected by the axis (SIMD lanes run
      // every branch of a per-lane choice, so one selection instead of three boxes and gradients).
      int n1 = 0, z1 = z + int(a == 2u);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) n1 += bitCount((far_row(a, i, j) >> uint(z1)) & 7u);
      ivec3 g1 = ivec3(voxel(far_row(a, 2, 1), z1) - voxel(far_row(a, 0, 1), z1),
                       voxel(far_row(a, 1, 2), z1) - voxel(far_row(a, 1, 0), z1),
                       voxel(far_row(a, 1, 1), z1 + 1) - voxel(far_row(a, 1, 1), z1 - 1));
      vec3 n = -vec3(gradient(1, 1, z) + g1);
      float len = length(n);
      n = len > 1e-6 ? n / len : vec3(unit) * (voxel(R[1][1], z) != 0 ? 1.0 : -1.0);
      vec3 ijk = vec3(origin + ivec3(x, y, z)) + crossing(box(0, 0, z), n1) * vec3(unit);
      vec3 pos = pc.origin_voxel.xyz + pc.origin_voxel.w * ijk;
      uint at = (v - pc.vertex_offset) * 3u;
      write_vertex(at, pos, n);
      ++v;
    }
    uint surf = surface_cubes(r00, r10, r01, r11);
    if (surf == 0u) continue;
    uint t = t0 + half_word(triangle_prefix[pair * 32u + (row >> 1u)], row);
    // Masks and first vertices of the rows (x + di, y + dj) a corner can be on (d = di + 2 dj): `own`
    // at z 0..7, in this block or, for x + di or y + dj = 8, in the neighbour whose row it is (the
    // window's halo rows are that neighbour's rows, so the mask comes from registers too); `up` at
    // z = 8, in the block above (only where cube z = 7 has a surface). So no corner needs a branch of
    // its own: a per-corner branch to a neighbour costs the whole SIMD group, and lane y = 7 takes it in
    // nearly every row. Vectors, not arrays: a per-lane component choice is a select, not a stack gather.
    uvec4 own_mask, own_first, up_mask = uvec4(0u), up_first = uvec4(0u);
    for (int d = 0; d < 4; ++d) {
      int di = d & 1, dj = d >> 1;
      own_mask[d] = slot_mask(R[1 + di][1 + dj] >> 1u, R[2 + di][1 + dj] >> 1u, R[1 + di][2 + dj] >> 1u);
      uint xy = uint(x + di >= 8) | (uint(y + dj >= 8) << 1u), r = uint(((x + di) & 7) * 8 + ((y + dj) & 7));
      uint p = xy == 0u ? pair : nb_pair[nbb + xy];
      own_first[d] = (xy == 0u ? v0 : nb_first[nbb + xy]) + half_word(prefix[p * 32u + (r >> 1u)], r);
      if ((surf & 0x80u) != 0u) {
        uint pu = nb_pair[nbb + (xy | 4u)];
        up_mask[d] = row_mask(pu, r);
        up_first[d] = nb_first[nbb + (xy | 4u)] + half_word(prefix[pu * 32u + (r >> 1u)], r);
      }
    }
    // One loop over the row's triangle corners (not cubes, then corners): the lanes' trip counts are
    // their rows' corner counts, so a lane with a five-triangle case does not hold up the others per cube.
    uint w = (t - pc.triangle_offset) * 3u, lo = 0u, hi = 0u, left = 0u, z = 0u;
    while (left != 0u || surf != 0u) {
      if (left == 0u) {
        z = uint(findLSB(surf));
        surf &= surf - 1u;
        uint m = cube_case(r00, r10, r01, r11, z);
        lo = table[kMcTableEdges + 2u * m];
        hi = table[kMcTableEdges + 2u * m + 1u];
        left = (hi >> 28u) * 3u;
      }
      uint edge = lo & 15u;  // the edge list, 4 bits a corner
      lo = (lo >> 4u) | (hi << 28u);
      hi >>= 4u;
      --left;
      ivec3 o = ivec3(x, y, int(z)) + edge_origin(edge);
      uint d = uint(o.x - x) | (uint(o.y - y) << 1u), bit = (edge >> 2u) * 8u + uint(o.z & 7);
      bool up = o.z >= 8;
      uint index = (up ? up_first[d] : own_first[d]) + uint(bitCount((up ? up_mask[d] : own_mask[d]) & ((1u << bit) - 1u)));
      write_index(w++, index - base);
    }
  }
}
