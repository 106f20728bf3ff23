// Marching cubes in compute shaders (shaders/mc_*.comp): count → scan → emit vertices → emit
// triangles, one invocation per cube block of the BrickSet the CPU reference uses too.
//
// Storage buffers are host-visible: on lavapipe (device memory is host memory) that saves the staging
// copies, and the outputs are read straight from the mapping. Outputs above one binding's range
// (lavapipe: 128 MiB) are emitted in chunks of blocks bound at offsets into the same buffers.
#include <chrono>
#include <cstring>

#include "mesh/mesh_internal.h"
#include "sonovox/gpu/gpu.h"
#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/shaders/mc_count_comp.h"
#include "sonovox/shaders/mc_emit_triangles_comp.h"
#include "sonovox/shaders/mc_emit_vertices_comp.h"
#include "sonovox/shaders/mc_scan_comp.h"

namespace sonovox {

namespace {

using namespace mesh_internal;
namespace sh = gpu::shader;

Result<gpu::Buffer> host_buffer(gpu::Context& ctx, size_t bytes, const char* name, const void* data = nullptr) {
  auto buf = gpu::Buffer::create(ctx, {.size = std::max<size_t>(bytes, 16), .memory = gpu::MemoryKind::HostVisible,
                                       .debug_name = name});
  if (!buf) return buf.error();
  if (data && bytes) std::memcpy(buf->mapped(), data, bytes);
  return buf;
}

// The case table, then the wanted-label bits (see kMcTable* in sonovox_shared.h).
std::vector<uint32_t> table_words(const McMode& mode) {
  const CaseTable& t = case_table();
  std::vector<uint32_t> words(sh::kMcTableWanted + 8, 0u);
  for (int m = 0; m < 256; ++m) {
    words[size_t(m)] = t.triangle_count[size_t(m)];
    for (int k = 0; k < 36; ++k) words[sh::kMcTableEdges + size_t(m) * 36 + size_t(k)] = t.edges[size_t(m)][size_t(k)];
  }
  for (int l = 0; l < 256; ++l) {
    if (mode.wanted[size_t(l)]) words[sh::kMcTableWanted + size_t(l) / 32] |= 1u << (l % 32);
  }
  return words;
}

constexpr VkDeviceSize kSlack = 64;

struct Chunk {
  uint32_t first_block, block_count;
  uint64_t v0, v1, t0, t1;  // vertex and triangle ranges bound (t0 a multiple of 4 for alignment)
};

std::vector<Chunk> plan_chunks(const std::vector<uint32_t>& offsets, uint32_t n, uint64_t range_bytes) {
  const uint64_t max_v = (range_bytes - kSlack) / sizeof(sh::McVertexGpu), max_t = (range_bytes - kSlack) / 12;
  std::vector<Chunk> chunks;
  uint32_t b = 0;
  while (b < n) {
    Chunk c{b, 0, offsets[b * 2], 0, offsets[b * 2 + 1] & ~3u, 0};
    uint32_t e = b;
    while (e < n && offsets[(e + 1) * 2] - c.v0 <= max_v && offsets[(e + 1) * 2 + 1] - c.t0 <= max_t) ++e;
    c.block_count = e - b;
    c.v1 = offsets[e * 2];
    c.t1 = offsets[e * 2 + 1];
    chunks.push_back(c);
    b = e;
  }
  return chunks;
}

struct Pipelines {
  gpu::ComputePipeline count, scan, emit_vertices, emit_triangles;
};

Result<Pipelines> make_pipelines(gpu::Context& ctx, uint32_t keys_split) {
  auto make = [&](std::span<const uint32_t> spirv, uint32_t bindings, uint32_t local, const char* name) {
    return gpu::ComputePipeline::create(ctx, {.spirv = spirv, .storage_buffer_count = bindings,
                                              .push_constant_size = sizeof(sh::McPush),
                                              .specialization = {local, keys_split}, .debug_name = name});
  };
  auto count = make(kMcCountCompSpv, 7, sh::kMcLocalSize, "mc_count");
  if (!count) return count.error();
  auto scan = gpu::ComputePipeline::create(ctx, {.spirv = kMcScanCompSpv, .storage_buffer_count = 8,
                                                 .push_constant_size = sizeof(sh::McPush), .debug_name = "mc_scan"});
  if (!scan) return scan.error();
  auto ev = make(kMcEmitVerticesCompSpv, 12, sh::kMcLocalSize, "mc_emit_vertices");
  if (!ev) return ev.error();
  auto et = make(kMcEmitTrianglesCompSpv, 12, sh::kMcLocalSize, "mc_emit_triangles");
  if (!et) return et.error();
  return Pipelines{std::move(*count), std::move(*scan), std::move(*ev), std::move(*et)};
}

}  // namespace

}  // namespace sonovox

uint64_t& sonovox::mesh_internal::gpu_output_chunk_bytes_for_tests() {
  static uint64_t bytes = 0;
  return bytes;
}

uint32_t& sonovox::mesh_internal::gpu_key_split_for_tests() {
  static uint32_t split = 0;
  return split;
}

namespace sonovox {

Result<MeshSet> marching_cubes_gpu(gpu::Context& ctx, const LabelVolume& volume, const MarchingCubesDesc& desc,
                                   GpuMeshTiming* timing) {
  const McMode mode = make_mode(desc.selection);
  const BrickSet bricks = build_bricks(volume, mode.skin);
  const uint32_t n = uint32_t(bricks.blocks.size());
  MeshSet empty;
  empty.voxel_mm = volume.voxel_mm();
  if (n == 0) return empty;
  const uint64_t range = ctx.limits().max_storage_buffer_range;
  if (uint64_t(n) * 27 * 4 > range) {
    return fail(ErrorCode::Unsupported, "marching cubes: ", n, " blocks need ", uint64_t(n) * 108,
                " bytes of neighbour table, above the device's storage-buffer range of ", range);
  }
  const uint64_t leaves = bricks.leaf_count();
  if (leaves > 2ull * sh::kMcLeavesPerBinding || sh::kMcLeavesPerBinding * 512ull > range) {
    return fail(ErrorCode::Unsupported, "marching cubes: ", leaves, " leaves exceed the two leaf bindings of ",
                sh::kMcLeavesPerBinding, " leaves");
  }
  const uint32_t keys_split = gpu_key_split_for_tests() ? gpu_key_split_for_tests() : sh::kMcKeysPerBinding;
  auto pipes = make_pipelines(ctx, keys_split);
  if (!pipes) return pipes.error();

  std::vector<uint32_t> owners(size_t(n) * 12, 0u);
  for (uint32_t b = 0; b < n; ++b) {
    std::memcpy(&owners[size_t(b) * 12], &bricks.owner_blocks[size_t(b) * 8], 32);
    for (int k = 0; k < 3; ++k) owners[size_t(b) * 12 + 8 + size_t(k)] = uint32_t(bricks.blocks[b][k]);
  }
  const std::vector<uint32_t> table = table_words(mode);
  const size_t leaves0 = std::min<uint64_t>(leaves, sh::kMcLeavesPerBinding);
  auto neighbors_buf = host_buffer(ctx, bricks.neighbors.size() * 4, "mc neighbors", bricks.neighbors.data());
  auto owners_buf = host_buffer(ctx, owners.size() * 4, "mc owners", owners.data());
  auto leaves0_buf = host_buffer(ctx, leaves0 * 512, "mc leaves 0", bricks.leaf_labels.data());
  auto leaves1_buf = host_buffer(ctx, (leaves - leaves0) * 512, "mc leaves 1", bricks.leaf_labels.data() + leaves0 * 128);
  auto table_buf = host_buffer(ctx, table.size() * 4, "mc table", table.data());
  auto counts_buf = host_buffer(ctx, size_t(n) * 8, "mc counts");
  auto masks_buf = host_buffer(ctx, size_t(n) * 128, "mc cube masks");
  auto offsets_buf = host_buffer(ctx, size_t(n + 1) * 8, "mc offsets");
  for (auto* b : {&neighbors_buf, &owners_buf, &leaves0_buf, &leaves1_buf, &table_buf, &counts_buf, &masks_buf, &offsets_buf}) {
    if (!*b) return b->error();
  }
  sh::McPush push{};
  push.skin = mode.skin ? 1u : 0u;
  push.block_count = n;
  push.origin_voxel = glm::vec4(glm::vec3(bricks.origin_mm), float(bricks.voxel_mm));

  auto pool = gpu::DescriptorPool::create(ctx, {.max_sets = 2, .max_storage_buffers = 15, .debug_name = "mc counts"});
  if (!pool) return pool.error();
  auto count_set = pool->allocate_storage_set(
      ctx, pipes->count,
      {{sh::kMcBindingNeighbors, &*neighbors_buf}, {sh::kMcBindingOwners, &*owners_buf},
       {sh::kMcBindingLeaves0, &*leaves0_buf}, {sh::kMcBindingLeaves1, &*leaves1_buf},
       {sh::kMcBindingTable, &*table_buf}, {sh::kMcBindingCounts, &*counts_buf},
       {sh::kMcBindingCubeMasks, &*masks_buf}});
  if (!count_set) return count_set.error();
  auto scan_set = pool->allocate_storage_set(
      ctx, pipes->scan,
      {{sh::kMcBindingNeighbors, &*neighbors_buf}, {sh::kMcBindingOwners, &*owners_buf},
       {sh::kMcBindingLeaves0, &*leaves0_buf}, {sh::kMcBindingLeaves1, &*leaves1_buf},
       {sh::kMcBindingTable, &*table_buf}, {sh::kMcBindingCounts, &*counts_buf},
       {sh::kMcBindingCubeMasks, &*masks_buf}, {sh::kMcBindingOffsets, &*offsets_buf}});
  if (!scan_set) return scan_set.error();
  auto timer1 = gpu::TimestampPool::create(ctx, 2);
  if (!timer1) return timer1.error();
  Status st = ctx.submit_and_wait([&](VkCommandBuffer cmd) -> Status {
    timer1->reset(cmd);
    uint32_t s = timer1->begin(cmd, "count");
    pipes->count.bind(cmd);
    pipes->count.bind_set(cmd, *count_set);
    pipes->count.push(cmd, push);
    auto d = gpu::dispatch_1d(ctx, cmd, pipes->count, n, sh::kMcLocalSize);
    if (!d) return d.error();
    timer1->end(cmd, s);
    gpu::compute_barrier(cmd);
    s = timer1->begin(cmd, "scan");
    pipes->scan.bind(cmd);
    pipes->scan.bind_set(cmd, *scan_set);
    pipes->scan.push(cmd, push);
    vkCmdDispatch(cmd, 1, 1, 1);
    timer1->end(cmd, s);
    return ok_status();
  });
  if (!st) return st.error();
  const auto offsets_span = offsets_buf->mapped_span<uint32_t>();
  const std::vector<uint32_t> offsets(offsets_span.begin(), offsets_span.begin() + long(n + 1) * 2);
  const uint64_t nv = offsets[size_t(n) * 2], nt = offsets[size_t(n) * 2 + 1];
  if (nv > 2ull * keys_split || keys_split * 4ull > range) {
    return fail(ErrorCode::Unsupported, "marching cubes: ", nv, " vertices exceed the two key bindings of ",
                sh::kMcKeysPerBinding, " keys");
  }
  const uint64_t keys0 = std::min<uint64_t>(nv, keys_split);
  auto keys_buf = host_buffer(ctx, keys0 * 4, "mc keys 0");
  auto keys1_buf = host_buffer(ctx, (nv - keys0) * 4, "mc keys 1");
  // kSlack bytes past the end let every chunk bind a non-empty range at its own offset.
  auto vertices_buf = host_buffer(ctx, nv * sizeof(sh::McVertexGpu) + kSlack, "mc vertices");
  auto triangles_buf = host_buffer(ctx, nt * 12 + kSlack, "mc triangles");
  for (auto* b : {&keys_buf, &keys1_buf, &vertices_buf, &triangles_buf}) {
    if (!*b) return b->error();
  }
  const uint64_t chunk_bytes = gpu_output_chunk_bytes_for_tests();
  const std::vector<Chunk> chunks = plan_chunks(offsets, n, chunk_bytes ? std::min(chunk_bytes, range) : range);
  auto emit_pool = gpu::DescriptorPool::create(
      ctx, {.max_sets = uint32_t(chunks.size() * 2), .max_storage_buffers = uint32_t(chunks.size() * 24),
            .debug_name = "mc emit"});
  if (!emit_pool) return emit_pool.error();
  std::vector<std::pair<VkDescriptorSet, VkDescriptorSet>> sets;
  for (const Chunk& c : chunks) {
    const gpu::StorageBinding b[12] = {
        {sh::kMcBindingNeighbors, &*neighbors_buf}, {sh::kMcBindingOwners, &*owners_buf},
        {sh::kMcBindingLeaves0, &*leaves0_buf},     {sh::kMcBindingLeaves1, &*leaves1_buf},
        {sh::kMcBindingTable, &*table_buf},         {sh::kMcBindingCounts, &*counts_buf},
        {sh::kMcBindingCubeMasks, &*masks_buf},
        {sh::kMcBindingOffsets, &*offsets_buf},     {sh::kMcBindingKeys, &*keys_buf},
        {sh::kMcBindingVertices, &*vertices_buf, c.v0 * sizeof(sh::McVertexGpu),
         std::max<VkDeviceSize>((c.v1 - c.v0) * sizeof(sh::McVertexGpu), kSlack)},
        {sh::kMcBindingTriangles, &*triangles_buf, c.t0 * 12, std::max<VkDeviceSize>((c.t1 - c.t0) * 12, kSlack)},
        {sh::kMcBindingKeys1, &*keys1_buf}};
    auto sv = emit_pool->allocate_storage_set(ctx, pipes->emit_vertices, std::span<const gpu::StorageBinding>(b, 12));
    if (!sv) return sv.error();
    auto stri = emit_pool->allocate_storage_set(ctx, pipes->emit_triangles, std::span<const gpu::StorageBinding>(b, 12));
    if (!stri) return stri.error();
    sets.emplace_back(*sv, *stri);
  }
  auto timer2 = gpu::TimestampPool::create(ctx, 2);
  if (!timer2) return timer2.error();
  st = ctx.submit_and_wait([&](VkCommandBuffer cmd) -> Status {
    timer2->reset(cmd);
    for (int pass = 0; pass < 2; ++pass) {
      const gpu::ComputePipeline& pipe = pass == 0 ? pipes->emit_vertices : pipes->emit_triangles;
      const uint32_t s = timer2->begin(cmd, pass == 0 ? "emit vertices" : "emit triangles");
      pipe.bind(cmd);
      for (size_t ci = 0; ci < chunks.size(); ++ci) {
        const Chunk& c = chunks[ci];
        if (c.v1 == c.v0) continue;  // no vertices, no triangles
        sh::McPush p = push;
        p.first_block = c.first_block;
        p.vertex_offset = uint32_t(c.v0);
        p.triangle_offset = uint32_t(c.t0);
        pipe.bind_set(cmd, pass == 0 ? sets[ci].first : sets[ci].second);
        pipe.push(cmd, p);
        auto d = gpu::dispatch_1d(ctx, cmd, pipe, c.block_count, sh::kMcLocalSize);
        if (!d) return d.error();
      }
      timer2->end(cmd, s);
      if (pass == 0) gpu::compute_barrier(cmd);
    }
    return ok_status();
  });
  if (!st) return st.error();
  if (timing) {
    timing->gpu_ms = 0;
    timing->stages_ms.clear();
    for (auto* t : {&*timer1, &*timer2}) {
      auto stages = t->read();
      if (!stages) return stages.error();
      for (const auto& s : *stages) {
        timing->stages_ms.emplace_back(s.label, s.ms);
        timing->gpu_ms += s.ms;
      }
    }
  }
  // Unpack (the vertex layer tags split the layers).
  const auto* gv = static_cast<const sh::McVertexGpu*>(vertices_buf->mapped());
  std::vector<uint8_t> layer(nv);
  std::vector<glm::vec3> positions(nv), normals(nv);
  for (size_t v = 0; v < nv; ++v) {
    positions[v] = {gv[v].px, gv[v].py, gv[v].pz};
    normals[v] = {gv[v].nx, gv[v].ny, gv[v].nz};
    layer[v] = uint8_t(gv[v].layer);
  }
  std::vector<uint32_t> indices(nt * 3);
  if (nt) std::memcpy(indices.data(), triangles_buf->mapped(), nt * 12);
  for (uint32_t i : indices) {
    if (i >= nv) return fail(ErrorCode::Internal, "marching cubes (GPU): a triangle refers to a vertex no block owns");
  }
  MeshSet set = split_layers(layer, std::move(positions), std::move(normals), std::move(indices), volume.voxel_mm());
  name_layers(set, volume.tissues());
  return set;
}

}  // namespace sonovox
