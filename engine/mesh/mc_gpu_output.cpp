// Where the GPU marching cubes' emit pass writes (engine/mesh/mc_gpu_internal.h): output chunks, the
// layers' own arrays imported as buffers (in place), or shared buffers unpacked into the layers.
//
// Why in place: the output is large (1 mm AustinMan, all tissues: 2.27 GB) and on a virtual machine
// faulting fresh memory in costs more than writing it (here 0.4 s per GB in 4 KiB pages; transparent
// huge pages, whose 2 MiB blocks the host hands back when they are freed, 0.1-6 s per GB). Emitting
// into shared buffers and copying them out faults 2 x 2.27 GB in and copies 2.27 GB; in place faults
// the layers' arrays once and copies nothing.
#include <algorithm>
#include <atomic>

#include <tbb/parallel_for.h>

#include "mesh/mc_gpu_internal.h"

namespace sonovox::mesh_internal {

std::vector<McLayerRange> mc_layer_ranges(const McPairs& pairs, const std::vector<uint32_t>& offsets) {
  std::vector<McLayerRange> ranges;
  for (uint32_t l = 0; l < 256; ++l) {
    const uint32_t p0 = pairs.label_first[l], p1 = pairs.label_first[l + 1];
    if (p0 == p1 || offsets[size_t(p1) * 2] == offsets[size_t(p0) * 2]) continue;  // no vertices, no triangles
    ranges.push_back({uint8_t(l), p0, p1, offsets[size_t(p0) * 2], offsets[size_t(p1) * 2], offsets[size_t(p0) * 2 + 1],
                      offsets[size_t(p1) * 2 + 1]});
  }
  return ranges;
}

std::vector<McChunk> mc_plan_chunks(const std::vector<uint32_t>& offsets, uint32_t p0, uint32_t p1, uint64_t v_base,
                                    uint64_t t_base, uint32_t align, uint64_t range_bytes, uint32_t layer) {
  const uint64_t max_v = (range_bytes - kMcSlack) / 12, max_t = (range_bytes - kMcSlack) / 12;
  auto down = [&](uint64_t x, uint64_t base) { return base + ((x - base) / align) * align; };
  std::vector<McChunk> chunks;
  uint32_t b = p0;
  while (b < p1) {
    McChunk c{b, 0, down(offsets[size_t(b) * 2], v_base), 0, down(offsets[size_t(b) * 2 + 1], t_base), 0, layer};
    uint32_t e = b;
    while (e < p1 && offsets[size_t(e + 1) * 2] - c.v0 <= max_v && offsets[size_t(e + 1) * 2 + 1] - c.t0 <= max_t) ++e;
    c.count = e - b;
    c.v1 = offsets[size_t(e) * 2];
    c.t1 = offsets[size_t(e) * 2 + 1];
    chunks.push_back(c);
    b = e;
  }
  return chunks;
}

McOutputs::Binding McOutputs::binding(const McChunk& c, int k, const gpu::Buffer& shared) const {
  const bool tri = k == 2;
  const uint64_t first = tri ? c.t0 : c.v0, last = tri ? c.t1 : c.v1;
  const VkDeviceSize bytes = std::max<VkDeviceSize>((last - first) * 12, kMcSlack);
  if (!in_place) return {&shared, first * 12, bytes};
  const McLayerRange& r = ranges[c.layer];
  return {&layer[c.layer][size_t(k)], layer_at[c.layer][size_t(k)] + (first - (tri ? r.t0 : r.v0)) * 12, bytes};
}

namespace {

// Sizes v to n elements with capacity for kMcSlack bytes more (a chunk's binding may reach past its
// last element); value-initialising them faults the pages in, here on the CPU's threads.
template <class T>
void size_for_import(std::vector<T>& v, size_t n) {
  v.reserve(n + (kMcSlack + sizeof(T) - 1) / sizeof(T));
  v.resize(n);
}

// The buffer over the aligned pages that hold v's storage (its capacity), and v's offset in it. Every
// page of that range holds some of v's bytes, so all of it is mapped.
template <class T>
Result<std::pair<gpu::Buffer, VkDeviceSize>> import_vector(gpu::Context& ctx, const std::vector<T>& v, const char* name,
                                                           bool device_address) {
  const uint64_t align = ctx.limits().min_imported_host_pointer_alignment;
  const uintptr_t data = reinterpret_cast<uintptr_t>(v.data());
  if (!ctx.features().external_memory_host || align == 0 || v.capacity() == 0) {
    return fail(ErrorCode::Unsupported, "marching cubes: importing '", name, "' needs VK_EXT_external_memory_host");
  }
  const uintptr_t lo = data / align * align, hi = (data + v.capacity() * sizeof(T) + align - 1) / align * align;
  auto buf = gpu::Buffer::import_host(ctx, reinterpret_cast<void*>(lo), hi - lo,
                                     {.device_address = device_address, .debug_name = name});
  if (!buf) return buf.error();
  return std::pair<gpu::Buffer, VkDeviceSize>{std::move(*buf), data - lo};
}

}  // namespace

Result<std::pair<gpu::Buffer, VkDeviceSize>> mc_import_input(gpu::Context& ctx, const std::vector<uint32_t>& words,
                                                             const char* name) {
  return import_vector(ctx, words, name, false);
}

Result<McOutputs> mc_outputs_in_place(gpu::Context& ctx, const McPairs& pairs, const std::vector<uint32_t>& offsets,
                                      const LabelVolume& volume, bool skin, bool device_address) {
  if (!ctx.features().external_memory_host || ctx.limits().min_imported_host_pointer_alignment == 0) {
    return fail(ErrorCode::Unsupported, "marching cubes: in-place outputs need VK_EXT_external_memory_host");
  }
  McOutputs out;
  out.in_place = true;
  out.ranges = mc_layer_ranges(pairs, offsets);
  out.set.voxel_mm = volume.voxel_mm();
  out.set.layers.resize(out.ranges.size());
  tbb::parallel_for(size_t(0), out.ranges.size() * 3, [&](size_t job) {
    const McLayerRange& r = out.ranges[job / 3];
    SurfaceMesh& m = out.set.layers[job / 3];
    if (job % 3 == 0) size_for_import(m.positions_mm, size_t(r.v1 - r.v0));
    if (job % 3 == 1) size_for_import(m.normals, size_t(r.v1 - r.v0));
    if (job % 3 == 2) size_for_import(m.indices, size_t(r.t1 - r.t0) * 3);
  });
  for (size_t i = 0; i < out.ranges.size(); ++i) {
    SurfaceMesh& m = out.set.layers[i];
    m.label = skin ? kSkinLayer : out.ranges[i].label;
    auto p = import_vector(ctx, m.positions_mm, "mc layer positions", device_address);
    if (!p) return p.error();
    auto n = import_vector(ctx, m.normals, "mc layer normals", device_address);
    if (!n) return n.error();
    auto t = import_vector(ctx, m.indices, "mc layer triangles", device_address);
    if (!t) return t.error();
    out.layer.push_back({std::move(p->first), std::move(n->first), std::move(t->first)});
    out.layer_at.push_back({p->second, n->second, t->second});
  }
  return out;
}

namespace {

// Every index of every layer names one of its vertices. In pieces of at most 4 Mi indices, so that the
// largest layers do not leave one thread alone at the end.
Status check_indices(const MeshSet& set) {
  constexpr size_t kPiece = size_t(1) << 22;
  std::vector<std::pair<uint32_t, size_t>> pieces;  // layer, first index
  for (uint32_t i = 0; i < set.layers.size(); ++i) {
    for (size_t k = 0; k < set.layers[i].indices.size(); k += kPiece) pieces.emplace_back(i, k);
  }
  std::atomic<bool> broken{false};
  tbb::parallel_for(size_t(0), pieces.size(), [&](size_t p) {
    const SurfaceMesh& m = set.layers[pieces[p].first];
    const size_t k0 = pieces[p].second, k1 = std::min(k0 + kPiece, m.indices.size());
    uint32_t worst = 0;
    for (size_t k = k0; k < k1; ++k) worst = std::max(worst, m.indices[k]);
    if (worst >= m.positions_mm.size()) broken = true;
  });
  if (broken) return fail(ErrorCode::Internal, "marching cubes (GPU): a triangle refers to a vertex outside its layer");
  return ok_status();
}

}  // namespace

Result<MeshSet> mc_finish_in_place(McOutputs&& out, const LabelVolume& volume) {
  out.layer.clear();  // the buffers go before the memory they import
  SVX_TRY(check_indices(out.set));
  name_layers(out.set, volume.tissues());
  return std::move(out.set);
}

Result<MeshSet> mc_unpack(const McPairs& pairs, const std::vector<uint32_t>& offsets, const gpu::Buffer& positions,
                          const gpu::Buffer& normals, const gpu::Buffer& triangles, const LabelVolume& volume,
                          bool skin) {
  const auto* gp = static_cast<const glm::vec3*>(positions.mapped());
  const auto* gn = static_cast<const glm::vec3*>(normals.mapped());
  const auto* gi = static_cast<const uint32_t*>(triangles.mapped());
  const std::vector<McLayerRange> ranges = mc_layer_ranges(pairs, offsets);
  MeshSet set;
  set.voxel_mm = volume.voxel_mm();
  set.layers.resize(ranges.size());
  // Three copies per layer (positions, normals, indices), in parallel.
  tbb::parallel_for(size_t(0), ranges.size() * 3, [&](size_t job) {
    const McLayerRange& r = ranges[job / 3];
    SurfaceMesh& m = set.layers[job / 3];
    if (job % 3 == 0) m.positions_mm.assign(gp + r.v0, gp + r.v1);
    if (job % 3 == 1) m.normals.assign(gn + r.v0, gn + r.v1);
    if (job % 3 == 2) m.indices.assign(gi + r.t0 * 3, gi + r.t1 * 3);
  });
  for (size_t i = 0; i < ranges.size(); ++i) set.layers[i].label = skin ? kSkinLayer : ranges[i].label;
  SVX_TRY(check_indices(set));
  name_layers(set, volume.tissues());
  return set;
}

}  // namespace sonovox::mesh_internal
