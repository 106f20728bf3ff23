#pragma once
// Private to engine/mesh: the CPU side of the GPU marching cubes (mc_gpu.cpp drives the passes,
// mc_gpu_pairs.cpp builds the pair lists, plans the output chunks and unpacks the layers).
#include <array>
#include <cstdint>
#include <vector>

#include "mesh/mesh_internal.h"
#include "sonovox/gpu/gpu.h"
#include "sonovox/mesh/marching_cubes.h"

namespace sonovox::mesh_internal {

// The GPU's work items: (block, surface) pairs, label by label (see kMcBindingPairs).
struct McPairs {
  std::vector<uint32_t> pairs;        // block | label << 24, by label then block
  std::vector<uint32_t> block_pairs;  // labels: n + 1 per block: first entry of the block's pairs
  std::vector<uint32_t> entries;      // labels: label << 24 | pair, grouped by block
  std::array<uint32_t, 257> label_first{};  // pairs of label L: [label_first[L], label_first[L + 1])
};
// Skin: one pair per block.
McPairs skin_pairs(uint32_t blocks);
// Labels: one pair per wanted label among each block's cube corners (`label_sets`: 8 words a block).
McPairs label_pairs(const uint32_t* label_sets, uint32_t blocks, const McMode& mode);

// The case table (see kMcTable* in sonovox_shared.h).
std::vector<uint32_t> mc_table_words();

// Bytes past the end of the output buffers, so every chunk binds a non-empty range at its own offset.
inline constexpr uint64_t kMcSlack = 64;
// A run of pairs whose vertices (12 bytes each per binding) and triangles fit one binding's range.
struct McChunk {
  uint32_t first, count;
  uint64_t v0, v1, t0, t1;  // vertex and triangle ranges bound (v0 and t0 multiples of 16: offsets aligned to 192 bytes)
};
// `offsets`: the scan's per-pair exclusive (vertex, triangle) offsets and the totals after them.
std::vector<McChunk> mc_plan_chunks(const std::vector<uint32_t>& offsets, uint32_t pairs, uint64_t range_bytes);

// The layers from the emitted positions, normals and (layer-relative) triangles; a triangle's index
// must name a vertex of its layer.
Result<MeshSet> mc_unpack(const McPairs& pairs, const std::vector<uint32_t>& offsets, const gpu::Buffer& positions,
                          const gpu::Buffer& normals, const gpu::Buffer& triangles, const LabelVolume& volume,
                          bool skin);

}  // namespace sonovox::mesh_internal
