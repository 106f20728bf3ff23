// The mesh stage's GPU structs and constants (marching cubes on the sparse grid), shared between its
// shaders (GLSL) and engine/mesh (engine/mesh/mesh_layout.h static_asserts their std430 layout). Apart
// from shaders/sonovox_shared.h so a change here rebuilds only this stage.
#ifndef SONOVOX_MESH_SHARED_H
#define SONOVOX_MESH_SHARED_H

#include "sonovox_shared.h"  // DispatchBase, kSpecLocalSizeX

#include "shared_begin.h"

// --- mesh: marching cubes on the sparse grid (shaders/mc_*.comp, engine/mesh/mc_gpu.cpp) ---------
// Work comes in "pairs": a cube block (8^3 cubes of the sparse grid's blocks, engine/mesh/mesh_internal.h)
// and one surface through it — the skin (one pair per block) or a tissue label present in the block's
// cube corners. One invocation per pair: its membership (body, or label == L) is loaded into 11 x 11 bit
// rows along z, and a vertex's index is its pair's offset plus the bits set before its slot in the pair's
// row masks. Pairs are ordered label by label, so every layer's vertices and triangles are contiguous.
SVX_CONST(uint, kMcLocalSize, 32u);
SVX_CONST(uint, kMcBindingNeighbors, 0u);    // uint, 27 per block: leaf index or kMcUniformBit | label
SVX_CONST(uint, kMcBindingOwners, 1u);       // uint, 12 per block: 8 block indices of b + (i&1, i>>1&1, i>>2&1), b.xyz, 0
SVX_CONST(uint, kMcBindingLeaves0, 2u);      // labels: uint, 128 per leaf (4 labels a word); skin: 16 per leaf (bits)
SVX_CONST(uint, kMcBindingLeaves1, 3u);      // labels: the leaves from kMcLeavesPerBinding on (skin: unused)
SVX_CONST(uint, kMcBindingTable, 4u);        // uint: 256 triangle counts, then 2 a case: its edge list (below)
SVX_CONST(uint, kMcBindingCounts, 5u);       // uint, 2 per pair: vertices, triangles
SVX_CONST(uint, kMcBindingPairs, 6u);        // uint per pair: block | label << 24 (skin: label 0)
SVX_CONST(uint, kMcBindingOffsets, 7u);      // uint, 2 per pair + 2: exclusive prefix sums (last pair: totals)
SVX_CONST(uint, kMcBindingPrefix, 8u);       // uint, 32 per pair: rows' exclusive vertex counts, 16 bits each
SVX_CONST(uint, kMcBindingRowMasks0, 9u);    // uint, 64 per pair: row x * 8 + y's owned edges, bit axis * 8 + z
SVX_CONST(uint, kMcBindingRowMasks1, 10u);   // the masks of pairs from kMcPairsPerMaskBinding on
SVX_CONST(uint, kMcBindingBlockPairs, 11u);  // labels: uint, n + 1 per block: first entry of the block's pairs
SVX_CONST(uint, kMcBindingPairEntries, 12u); // labels: uint, label << 24 | pair, grouped by block
SVX_CONST(uint, kMcBindingLayerBase, 13u);   // uint, 256: first vertex of each label's layer
SVX_CONST(uint, kMcBindingPositions, 14u);   // float, 3 per vertex: world mm (chunk-bound)
SVX_CONST(uint, kMcBindingNormals, 15u);     // float, 3 per vertex: unit outward normal (chunk-bound)
SVX_CONST(uint, kMcBindingTriangles, 16u);   // uint, 3 per triangle: index in its layer (chunk-bound)
SVX_CONST(uint, kMcBindingLabelSets, 17u);   // labels: uint, 8 per block: bit L = label L in the cube corners
SVX_CONST(uint, kMcBindingTrianglePrefix, 18u);  // uint, 32 per pair: rows' exclusive triangle counts, 16 bits each
SVX_CONST(uint, kMcBindingCount, 19u);       // every mc pipeline's set has bindings 0 .. kMcBindingCount - 1
SVX_CONST(uint, kMcEmitLanes, 8u);           // mc_emit: an invocation per y of a pair (rows x = 0..7)
SVX_CONST(uint, kMcEmitPairsPerGroup, 4u);   // mc_emit: pairs a workgroup
SVX_CONST(uint, kMcPairsPerMaskBinding, 524288u);  // 128 MiB of row masks per binding (lavapipe's range)
SVX_CONST(uint, kMcUniformBit, 0x80000000u);
SVX_CONST(uint, kMcLeavesPerBinding, 262144u);  // 128 MiB of leaves per binding (lavapipe's range limit)
SVX_CONST(uint, kMcTableEdges, 256u);           // start of the edge lists: per case, corner k's edge in bits 4k of
                                                // words (2m, 2m + 1), triangle count in the top 4 bits
SVX_CONST(uint, kMcSpecSkin, 1u);               // specialization constant id: 1 skin, 0 labels
SVX_CONST(uint, kMcSpecMaskSplit, 2u);          // specialization constant id: pair where masks1 starts
SVX_CONST(float, kMcMinCrossing, 0.1f);  // vertices stay this far (in edge lengths) from cube corners

struct McPush {
  DispatchBase dispatch;  // over the pairs (or blocks, for mc_labels) of this launch
  uint first;             // pair (block) index of dispatch element 0
  uint total;             // all pairs (the scan), or blocks
  uint vertex_offset;     // global index of element 0 of the vertex bindings
  uint triangle_offset;   // global index of triangle 0 of the triangle binding
  vec4 origin_voxel;      // world origin (mm) of voxel (0,0,0)'s centre, voxel size (mm)
  uvec4 outputs;          // mc_emit_bda: device addresses of the bound vertex ranges: positions xy, normals zw
  uvec4 triangles;        // mc_emit_bda: xy, the bound triangle range's device address (zw 0)
};
// --- end mesh ----------------------------------------------------------------------------------

#include "shared_end.h"
#endif
