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

// The case table (see kMcTable* in shaders/mesh_shared.h).
std::vector<uint32_t> mc_table_words();

// Bytes past the end of the output buffers, so every chunk binds a non-empty range at its own offset.
inline constexpr uint64_t kMcSlack = 64;

// One output layer: its label, pairs and (global) vertex and triangle ranges.
struct McLayerRange {
  uint8_t label;
  uint32_t p0, p1;
  uint64_t v0, v1, t0, t1;
};
// The layers with vertices, in label order.
std::vector<McLayerRange> mc_layer_ranges(const McPairs& pairs, const std::vector<uint32_t>& offsets);

// A run of pairs whose vertices (12 bytes each per binding) and triangles fit one binding's range.
struct McChunk {
  uint32_t first, count;
  uint64_t v0, v1, t0, t1;  // vertex and triangle ranges bound (global numbers)
  uint32_t layer;           // index into the layer ranges (in-place outputs); kMcAllLayers otherwise
};
inline constexpr uint32_t kMcAllLayers = 0xffffffffu;
// Chunks over pairs [p0, p1): the bound ranges start at v_base + a multiple of `align` vertices (and
// t_base + a multiple of `align` triangles), so their byte offsets keep the binding's alignment.
// `offsets`: the scan's per-pair exclusive (vertex, triangle) offsets and the totals after them.
std::vector<McChunk> mc_plan_chunks(const std::vector<uint32_t>& offsets, uint32_t p0, uint32_t p1, uint64_t v_base,
                                    uint64_t t_base, uint32_t align, uint64_t range_bytes, uint32_t layer);

// Where the emit pass writes. In place (VK_EXT_external_memory_host): straight into the layers' own
// arrays, sized from the scan and imported as buffers, so nothing is copied afterwards and the memory is
// faulted in once. Otherwise: three shared buffers over every layer, copied out by mc_unpack().
struct McOutputs {
  bool in_place = false;
  std::vector<McLayerRange> ranges;
  MeshSet set;                                      // in place: the layers being written
  std::vector<std::array<gpu::Buffer, 3>> layer;    // in place: positions, normals, triangles per layer
  std::vector<std::array<VkDeviceSize, 3>> layer_at; // in place: byte offset of each array in its buffer
  // The binding (buffer, offset, range) of output k (0 positions, 1 normals, 2 triangles) for a chunk.
  struct Binding {
    const gpu::Buffer* buffer;
    VkDeviceSize offset, range;
  };
  Binding binding(const McChunk& c, int k, const gpu::Buffer& shared) const;  // shared: output k's shared buffer
};
// The in-place outputs, or a reason why they cannot be had (the caller then uses shared buffers);
// `device_address`: the buffers get device addresses (the emit pass writes through them).
Result<McOutputs> mc_outputs_in_place(gpu::Context& ctx, const McPairs& pairs, const std::vector<uint32_t>& offsets,
                                      const LabelVolume& volume, bool skin, bool device_address);
// An input read in place (VK_EXT_external_memory_host; the shaders only read it): the buffer over the
// pages that hold `words`, and the offset of words[0] in it.
Result<std::pair<gpu::Buffer, VkDeviceSize>> mc_import_input(gpu::Context& ctx, const std::vector<uint32_t>& words,
                                                             const char* name);
// After the emit: checks that every triangle names a vertex of its layer and names the layers.
Result<MeshSet> mc_finish_in_place(McOutputs&& out, const LabelVolume& volume);

// The layers from the emitted positions, normals and (layer-relative) triangles; a triangle's index
// must name a vertex of its layer.
Result<MeshSet> mc_unpack(const McPairs& pairs, const std::vector<uint32_t>& offsets, const gpu::Buffer& positions,
                          const gpu::Buffer& normals, const gpu::Buffer& triangles, const LabelVolume& volume,
                          bool skin);

}  // namespace sonovox::mesh_internal
