// Marching cubes in compute shaders (shaders/mc_*.comp) over the BrickSet the CPU reference uses too:
// [labels →] count → scan → emit, one invocation per (block, surface) pair (see shaders/mesh_shared.h).
// Labels mode first reads each block's labels on the GPU (mc_labels.comp) and makes one pair per
// wanted label present; the skin has one pair per block and reads membership bits.
//
// Storage buffers are host-visible: on lavapipe (device memory is host memory) that saves the staging
// copies, and the outputs are read straight from the mapping. Outputs above one binding's range
// (lavapipe: 128 MiB) are emitted in chunks of pairs bound at offsets into the same buffers.
#include <cstring>
#include <optional>
#include <tuple>

#include "mesh/mc_gpu_internal.h"
#include "sonovox/shaders/mc_count_comp.h"
#include "sonovox/shaders/mc_emit_bda_comp.h"
#include "sonovox/shaders/mc_emit_comp.h"
#include "sonovox/shaders/mc_labels_comp.h"
#include "sonovox/shaders/mc_scan_comp.h"

uint64_t& sonovox::mesh_internal::gpu_output_chunk_bytes_for_tests() {
  static uint64_t bytes = 0;
  return bytes;
}

uint32_t& sonovox::mesh_internal::gpu_mask_split_for_tests() {
  static uint32_t split = 0;
  return split;
}

bool& sonovox::mesh_internal::gpu_copy_outputs_for_tests() {
  static bool copy = false;
  return copy;
}

bool& sonovox::mesh_internal::gpu_emit_bindings_for_tests() {
  static bool bindings = false;
  return bindings;
}

namespace sonovox {

namespace {

using namespace mesh_internal;
namespace sh = gpu::shader;
constexpr uint32_t kBindings = sh::kMcBindingCount;

Result<gpu::Buffer> host_buffer(gpu::Context& ctx, size_t bytes, const char* name, const void* data = nullptr,
                                bool device_address = false) {
  auto buf = gpu::Buffer::create(ctx, {.size = std::max<size_t>(bytes, 16), .memory = gpu::MemoryKind::HostVisible,
                                       .device_address = device_address, .debug_name = name});
  if (!buf) return buf.error();
  if (data && bytes) std::memcpy(buf->mapped(), data, bytes);
  return buf;
}

// One descriptor layout (bindings 0 .. kMcBindingCount - 1) for every pass; a pass binds what it reads.
struct Pipelines {
  gpu::ComputePipeline labels, count, scan, emit;  // labels: labels mode only
};

// `bda`: the emit pass writes through buffer device addresses (mc_emit_bda.comp).
Result<Pipelines> make_pipelines(gpu::Context& ctx, bool skin, uint32_t mask_split, bool bda) {
  auto make = [&](std::span<const uint32_t> spirv, const char* name) {
    return gpu::ComputePipeline::create(ctx, {.spirv = spirv, .storage_buffer_count = kBindings,
                                              .push_constant_size = sizeof(sh::McPush),
                                              .specialization = {sh::kMcLocalSize, skin ? 1u : 0u, mask_split},
                                              .debug_name = name});
  };
  Pipelines p;
  if (!skin) {
    auto labels = make(kMcLabelsCompSpv, "mc_labels");
    if (!labels) return labels.error();
    p.labels = std::move(*labels);
  }
  auto count = make(kMcCountCompSpv, "mc_count");
  if (!count) return count.error();
  auto scan = gpu::ComputePipeline::create(ctx, {.spirv = kMcScanCompSpv, .storage_buffer_count = kBindings,
                                                 .push_constant_size = sizeof(sh::McPush), .debug_name = "mc_scan"});
  if (!scan) return scan.error();
  auto emit = gpu::ComputePipeline::create(ctx, {.spirv = bda ? std::span<const uint32_t>(kMcEmitBdaCompSpv)
                                                                : std::span<const uint32_t>(kMcEmitCompSpv), .storage_buffer_count = kBindings,
                                                 .push_constant_size = sizeof(sh::McPush),
                                                 .specialization = {sh::kMcEmitLanes * sh::kMcEmitPairsPerGroup, skin ? 1u : 0u, mask_split},
                                                 .debug_name = "mc_emit"});
  if (!emit) return emit.error();
  p.count = std::move(*count);
  p.scan = std::move(*scan);
  p.emit = std::move(*emit);
  return p;
}

// The buffers of one run; `binding()` lists them in binding order, outputs at a chunk's offsets.
struct Buffers {
  std::array<gpu::Buffer, kBindings> b;
  // Bindings that view part of another binding's buffer (the leaves in place): (buffer binding, offset,
  // range), or range 0 for the binding's own whole buffer.
  std::array<std::tuple<uint32_t, VkDeviceSize, VkDeviceSize>, kBindings> view{};
  std::vector<gpu::StorageBinding> bindings(const McChunk* chunk = nullptr, const McOutputs* outputs = nullptr) const {
    std::vector<gpu::StorageBinding> out;
    for (uint32_t i = 0; i < kBindings; ++i) {
      const auto [src, offset, range] = view[i];
      out.push_back(range ? gpu::StorageBinding{i, &b[src], offset, range} : gpu::StorageBinding{i, &b[i]});
    }
    if (chunk) {
      const uint32_t at[3] = {sh::kMcBindingPositions, sh::kMcBindingNormals, sh::kMcBindingTriangles};
      for (int k = 0; k < 3; ++k) {
        const McOutputs::Binding o = outputs->binding(*chunk, k, b[at[k]]);
        out[at[k]] = {at[k], o.buffer, o.offset, o.range};
      }
    }
    return out;
  }
  Status set(gpu::Context& ctx, uint32_t binding, size_t bytes, const char* name, const void* data = nullptr,
             bool device_address = false) {
    auto buf = host_buffer(ctx, bytes, name, data, device_address);
    if (!buf) return buf.error();
    b[binding] = std::move(*buf);
    return ok_status();
  }
};

// Records one 1-D pass over `count` elements; element 0 is pair (or block) `first`.
Status record_pass(gpu::Context& ctx, VkCommandBuffer cmd, const gpu::ComputePipeline& pipe, VkDescriptorSet set,
                   sh::McPush push, uint32_t first, uint32_t count, uint32_t local_size = sh::kMcLocalSize) {
  pipe.bind(cmd);
  pipe.bind_set(cmd, set);
  push.first = first;
  pipe.push(cmd, push);
  auto d = gpu::dispatch_1d(ctx, cmd, pipe, count, local_size);
  if (!d) return d.error();
  return ok_status();
}

Result<VkDescriptorSet> make_set(gpu::Context& ctx, gpu::DescriptorPool& pool, const gpu::ComputePipeline& pipe,
                                 const std::vector<gpu::StorageBinding>& b) {
  return pool.allocate_storage_set(ctx, pipe, std::span<const gpu::StorageBinding>(b.data(), b.size()));
}

Status read_stages(gpu::TimestampPool& timer, GpuMeshTiming* timing) {
  if (!timing) return ok_status();
  auto stages = timer.read();
  if (!stages) return stages.error();
  for (const auto& s : *stages) {
    timing->stages_ms.emplace_back(s.label, s.ms);
    timing->gpu_ms += s.ms;
  }
  return ok_status();
}

// One submission with `scopes` timestamp scopes, which record(cmd, timer) opens and closes; their GPU times
// go to `timing`.
template <class Record>
Status timed_submit(gpu::Context& ctx, uint32_t scopes, GpuMeshTiming* timing, Record&& record) {
  auto timer = gpu::TimestampPool::create(ctx, scopes);
  if (!timer) return timer.error();
  SVX_TRY(ctx.submit_and_wait([&](VkCommandBuffer cmd) -> Status {
    timer->reset(cmd);
    return record(cmd, *timer);
  }));
  return read_stages(*timer, timing);
}

}  // namespace

Result<MeshSet> marching_cubes_gpu(gpu::Context& ctx, const LabelVolume& volume, const MarchingCubesDesc& desc,
                                   GpuMeshTiming* timing) {
  const McMode mode = make_mode(desc.selection);
  const BrickSet bricks = build_bricks(volume, mode.skin, mode.skin ? BrickLeaves::Bits : BrickLeaves::Labels);
  const uint32_t n = uint32_t(bricks.blocks.size());
  if (timing) *timing = {};
  MeshSet empty;
  empty.voxel_mm = volume.voxel_mm();
  if (n == 0) return empty;
  const uint64_t range = ctx.limits().max_storage_buffer_range;
  const uint64_t leaves = bricks.leaf_count();
  if (uint64_t(n) * 27 * 4 > range || n >= (1u << 24)) {
    return fail(ErrorCode::Unsupported, "marching cubes: ", n, " blocks need ", uint64_t(n) * 108,
                " bytes of neighbour table, above the device's storage-buffer range of ", range, " (or 2^24 blocks)");
  }
  if (mode.skin ? leaves * 64 > range : (leaves > 2ull * sh::kMcLeavesPerBinding || sh::kMcLeavesPerBinding * 512ull > range)) {
    return fail(ErrorCode::Unsupported, "marching cubes: ", leaves, " leaves exceed the device's leaf bindings");
  }
  const uint32_t mask_split = gpu_mask_split_for_tests() ? gpu_mask_split_for_tests() : sh::kMcPairsPerMaskBinding;
  const bool bda = ctx.features().buffer_device_address && !gpu_emit_bindings_for_tests();
  auto pipes = make_pipelines(ctx, mode.skin, mask_split, bda);
  if (!pipes) return pipes.error();

  // Inputs, and 16-byte placeholders for what a pass does not read yet.
  Buffers buf;
  const std::vector<uint32_t> table = mc_table_words();
  std::vector<uint32_t> owners(size_t(n) * 12, 0u);
  for (uint32_t b = 0; b < n; ++b) {
    std::memcpy(&owners[size_t(b) * 12], &bricks.owner_blocks[size_t(b) * 8], 32);
    for (int k = 0; k < 3; ++k) owners[size_t(b) * 12 + 8 + size_t(k)] = uint32_t(bricks.blocks[b][k]);
  }
  const std::vector<uint32_t>& leaf_words = mode.skin ? bricks.leaf_bits : bricks.leaf_labels;
  const size_t leaves0 = mode.skin ? leaves : std::min<uint64_t>(leaves, sh::kMcLeavesPerBinding);
  const size_t leaf_bytes = mode.skin ? 64 : 512;
  for (uint32_t i = 0; i < kBindings; ++i) {
    SVX_TRY(buf.set(ctx, i, 16, "mc unused"));
  }
  for (Status s : {buf.set(ctx, sh::kMcBindingNeighbors, bricks.neighbors.size() * 4, "mc neighbors", bricks.neighbors.data()),
                   buf.set(ctx, sh::kMcBindingOwners, owners.size() * 4, "mc owners", owners.data()),
                   buf.set(ctx, sh::kMcBindingTable, table.size() * 4, "mc table", table.data())}) {
    if (!s) return s.error();
  }
  // The leaves (the largest input) read in place where the device imports host memory, else copied.
  std::optional<std::pair<gpu::Buffer, VkDeviceSize>> leaves_in_place;
  if (leaves > 0 && !gpu_copy_outputs_for_tests()) {
    if (auto imported = mc_import_input(ctx, leaf_words, "mc leaves")) leaves_in_place = std::move(*imported);
  }
  if (leaves_in_place) {
    const VkDeviceSize at = leaves_in_place->second, bytes0 = leaves0 * leaf_bytes, bytes1 = (leaves - leaves0) * leaf_bytes;
    buf.b[sh::kMcBindingLeaves0] = std::move(leaves_in_place->first);
    buf.view[sh::kMcBindingLeaves0] = {sh::kMcBindingLeaves0, at, bytes0};
    if (bytes1) buf.view[sh::kMcBindingLeaves1] = {sh::kMcBindingLeaves0, at + bytes0, bytes1};
  } else {
    for (Status s : {buf.set(ctx, sh::kMcBindingLeaves0, leaves0 * leaf_bytes, "mc leaves 0", leaf_words.data()),
                     buf.set(ctx, sh::kMcBindingLeaves1, (leaves - leaves0) * leaf_bytes, "mc leaves 1",
                             leaf_words.data() + leaves0 * leaf_bytes / 4)}) {
      if (!s) return s.error();
    }
  }
  sh::McPush push{};
  push.origin_voxel = glm::vec4(glm::vec3(bricks.origin_mm), float(bricks.voxel_mm));
  auto pool = gpu::DescriptorPool::create(ctx, {.max_sets = 3, .max_storage_buffers = 3 * kBindings, .debug_name = "mc"});
  if (!pool) return pool.error();

  McPairs pairs;
  if (mode.skin) {
    pairs = skin_pairs(n);
  } else {
    SVX_TRY(buf.set(ctx, sh::kMcBindingLabelSets, size_t(n) * 32, "mc label sets"));
    auto set = make_set(ctx, *pool, pipes->labels, buf.bindings());
    if (!set) return set.error();
    push.total = n;
    SVX_TRY(timed_submit(ctx, 1, timing, [&](VkCommandBuffer cmd, gpu::TimestampPool& timer) -> Status {
      const uint32_t s = timer.begin(cmd, "labels");
      SVX_TRY(record_pass(ctx, cmd, pipes->labels, *set, push, 0, n));
      timer.end(cmd, s);
      return ok_status();
    }));
    pairs = label_pairs(static_cast<const uint32_t*>(buf.b[sh::kMcBindingLabelSets].mapped()), n, mode);
    SVX_TRY(buf.set(ctx, sh::kMcBindingBlockPairs, pairs.block_pairs.size() * 4, "mc block pairs", pairs.block_pairs.data()));
    SVX_TRY(buf.set(ctx, sh::kMcBindingPairEntries, pairs.entries.size() * 4, "mc pair entries", pairs.entries.data()));
  }
  const uint32_t np = uint32_t(pairs.pairs.size());
  if (np == 0) return empty;
  const uint32_t masks0 = std::min(np, mask_split);
  if (uint64_t(masks0) * 256 > range || uint64_t(np - masks0) * 256 > range || uint64_t(np) * 128 > range) {
    return fail(ErrorCode::Unsupported, "marching cubes: ", np, " block surfaces exceed the two row-mask bindings of ",
                sh::kMcPairsPerMaskBinding, " each");
  }
  for (Status s : {buf.set(ctx, sh::kMcBindingPairs, size_t(np) * 4, "mc pairs", pairs.pairs.data()),
                   buf.set(ctx, sh::kMcBindingCounts, size_t(np) * 8, "mc counts"),
                   buf.set(ctx, sh::kMcBindingOffsets, size_t(np + 1) * 8, "mc offsets"),
                   buf.set(ctx, sh::kMcBindingPrefix, size_t(np) * 128, "mc row vertex prefix counts"),
                   buf.set(ctx, sh::kMcBindingTrianglePrefix, size_t(np) * 128, "mc row triangle prefix counts"),
                   buf.set(ctx, sh::kMcBindingRowMasks0, size_t(masks0) * 256, "mc row masks 0"),
                   buf.set(ctx, sh::kMcBindingRowMasks1, size_t(np - masks0) * 256, "mc row masks 1")}) {
    if (!s) return s.error();
  }
  auto count_set = make_set(ctx, *pool, pipes->count, buf.bindings());
  if (!count_set) return count_set.error();
  push.total = np;
  SVX_TRY(timed_submit(ctx, 2, timing, [&](VkCommandBuffer cmd, gpu::TimestampPool& timer) -> Status {
    uint32_t s = timer.begin(cmd, "count");
    SVX_TRY(record_pass(ctx, cmd, pipes->count, *count_set, push, 0, np));
    timer.end(cmd, s);
    gpu::compute_barrier(cmd);
    s = timer.begin(cmd, "scan");
    pipes->scan.bind(cmd);
    pipes->scan.bind_set(cmd, *count_set);
    pipes->scan.push(cmd, push);
    vkCmdDispatch(cmd, 1, 1, 1);
    timer.end(cmd, s);
    return ok_status();
  }));
  const auto offsets_span = buf.b[sh::kMcBindingOffsets].mapped_span<uint32_t>();
  const std::vector<uint32_t> offsets(offsets_span.begin(), offsets_span.begin() + long(np + 1) * 2);
  const uint64_t nv = offsets[size_t(np) * 2], nt = offsets[size_t(np) * 2 + 1];
  std::vector<uint32_t> layer_base(256, 0u);
  for (uint32_t l = 0; l < 256; ++l) layer_base[l] = offsets[size_t(pairs.label_first[l]) * 2];
  SVX_TRY(buf.set(ctx, sh::kMcBindingLayerBase, 256 * 4, "mc layer bases", layer_base.data()));
  // In place where the device imports host memory (any failure there: the shared buffers).
  McOutputs out;
  if (!gpu_copy_outputs_for_tests()) {
    if (auto in_place = mc_outputs_in_place(ctx, pairs, offsets, volume, mode.skin, bda)) out = std::move(*in_place);
  }
  if (!out.in_place) {
    for (Status s : {buf.set(ctx, sh::kMcBindingPositions, nv * 12 + kMcSlack, "mc positions", nullptr, bda),
                     buf.set(ctx, sh::kMcBindingNormals, nv * 12 + kMcSlack, "mc normals", nullptr, bda),
                     buf.set(ctx, sh::kMcBindingTriangles, nt * 12 + kMcSlack, "mc triangles", nullptr, bda)}) {
      if (!s) return s.error();
    }
  }
  const uint64_t chunk_bytes = gpu_output_chunk_bytes_for_tests() ? std::min(gpu_output_chunk_bytes_for_tests(), range) : range;
  std::vector<McChunk> chunks;
  if (out.in_place) {  // chunks inside a layer, bound at multiples of 4 x 12 bytes into its arrays
    for (uint32_t i = 0; i < uint32_t(out.ranges.size()); ++i) {
      const McLayerRange& r = out.ranges[i];
      for (const McChunk& c : mc_plan_chunks(offsets, r.p0, r.p1, r.v0, r.t0, 4, chunk_bytes, i)) chunks.push_back(c);
    }
  } else {  // chunks over every pair, bound at multiples of 16 x 12 bytes into the shared buffers
    chunks = mc_plan_chunks(offsets, 0, np, 0, 0, 16, chunk_bytes, kMcAllLayers);
  }
  auto emit_pool = gpu::DescriptorPool::create(
      ctx, {.max_sets = uint32_t(chunks.size()), .max_storage_buffers = uint32_t(chunks.size()) * kBindings,
            .debug_name = "mc emit"});
  if (!emit_pool) return emit_pool.error();
  std::vector<VkDescriptorSet> sets;
  for (const McChunk& c : chunks) {
    auto set = make_set(ctx, *emit_pool, pipes->emit, buf.bindings(&c, &out));
    if (!set) return set.error();
    sets.push_back(*set);
  }
  SVX_TRY(timed_submit(ctx, 1, timing, [&](VkCommandBuffer cmd, gpu::TimestampPool& timer) -> Status {
    const uint32_t s = timer.begin(cmd, "emit");
    for (size_t ci = 0; ci < chunks.size(); ++ci) {
      const McChunk& c = chunks[ci];
      if (c.v1 == c.v0) continue;  // no vertices, no triangles
      sh::McPush p = push;
      p.vertex_offset = uint32_t(c.v0);
      p.triangle_offset = uint32_t(c.t0);
      if (bda) {  // what the bindings bind, as addresses
        uint64_t at[3];
        for (int k = 0; k < 3; ++k) {
          const McOutputs::Binding o = out.binding(c, k, buf.b[k == 0 ? sh::kMcBindingPositions
                                                                  : k == 1 ? sh::kMcBindingNormals : sh::kMcBindingTriangles]);
          at[k] = o.buffer->device_address() + o.offset;
        }
        p.outputs = glm::uvec4(uint32_t(at[0]), uint32_t(at[0] >> 32), uint32_t(at[1]), uint32_t(at[1] >> 32));
        p.triangles = glm::uvec4(uint32_t(at[2]), uint32_t(at[2] >> 32), 0u, 0u);
      }
      SVX_TRY(record_pass(ctx, cmd, pipes->emit, sets[ci], p, c.first, c.count * sh::kMcEmitLanes,
                          sh::kMcEmitLanes * sh::kMcEmitPairsPerGroup));
    }
    timer.end(cmd, s);
    return ok_status();
  }));
  if (timing) timing->outputs_in_place = out.in_place;
  if (out.in_place) return mc_finish_in_place(std::move(out), volume);
  return mc_unpack(pairs, offsets, buf.b[sh::kMcBindingPositions], buf.b[sh::kMcBindingNormals],
                   buf.b[sh::kMcBindingTriangles], volume, mode.skin);
}

}  // namespace sonovox
