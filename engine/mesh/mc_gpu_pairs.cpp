// The CPU side of the GPU marching cubes (engine/mesh/mc_gpu_internal.h): pair lists, output chunks
// and unpacking the layers. Pairs come label by label, so a layer is one contiguous run of vertices
// and triangles: unpacking is a copy per layer, without a remap.
#include <algorithm>
#include <atomic>
#include <bit>
#include <cstring>

#include <tbb/parallel_for.h>
#ifdef __linux__
#include <sys/mman.h>
#endif

#include "mesh/mc_gpu_internal.h"

namespace sonovox::mesh_internal {

McPairs skin_pairs(uint32_t blocks) {
  McPairs p;
  p.pairs.resize(blocks);
  for (uint32_t b = 0; b < blocks; ++b) p.pairs[b] = b;
  std::fill(p.label_first.begin() + 1, p.label_first.end(), blocks);
  return p;
}

McPairs label_pairs(const uint32_t* label_sets, uint32_t blocks, const McMode& mode) {
  std::array<uint32_t, 8> wanted{};  // the selection as 256 bits, air never
  for (uint32_t l = 1; l < 256; ++l) wanted[l / 32] |= uint32_t(mode.wanted[l]) << (l % 32);
  // Calls f(label) for each wanted label of block b, ascending.
  auto for_each_label = [&](uint32_t b, auto&& f) {
    for (uint32_t w = 0; w < 8; ++w) {
      for (uint32_t bits = label_sets[size_t(b) * 8 + w] & wanted[w]; bits; bits &= bits - 1) {
        f(w * 32 + uint32_t(std::countr_zero(bits)));
      }
    }
  };
  std::array<uint32_t, 256> count{};
  for (uint32_t b = 0; b < blocks; ++b) for_each_label(b, [&](uint32_t l) { ++count[l]; });
  McPairs p;
  for (uint32_t l = 0; l < 256; ++l) p.label_first[l + 1] = p.label_first[l] + count[l];
  const uint32_t total = p.label_first[256];
  p.pairs.resize(total);
  p.entries.reserve(total);
  p.block_pairs.resize(size_t(blocks) + 1);
  std::array<uint32_t, 256> next{};
  for (uint32_t l = 0; l < 256; ++l) next[l] = p.label_first[l];
  for (uint32_t b = 0; b < blocks; ++b) {
    p.block_pairs[b] = uint32_t(p.entries.size());
    for_each_label(b, [&](uint32_t l) {
      const uint32_t pair = next[l]++;
      p.pairs[pair] = b | (l << 24);
      p.entries.push_back((l << 24) | pair);
    });
  }
  p.block_pairs[blocks] = uint32_t(p.entries.size());
  return p;
}

std::vector<uint32_t> mc_table_words() {
  const CaseTable& t = case_table();
  std::vector<uint32_t> words(gpu::shader::kMcTableEdges + 256 * 36, 0u);
  for (int m = 0; m < 256; ++m) {
    words[size_t(m)] = t.triangle_count[size_t(m)];
    for (int k = 0; k < 36; ++k) {
      words[gpu::shader::kMcTableEdges + size_t(m) * 36 + size_t(k)] = t.edges[size_t(m)][size_t(k)];
    }
  }
  return words;
}

std::vector<McChunk> mc_plan_chunks(const std::vector<uint32_t>& offsets, uint32_t n, uint64_t range_bytes) {
  const uint64_t max_v = (range_bytes - kMcSlack) / 12, max_t = (range_bytes - kMcSlack) / 12;
  std::vector<McChunk> chunks;
  uint32_t b = 0;
  while (b < n) {
    McChunk c{b, 0, offsets[b * 2] & ~15u, 0, offsets[b * 2 + 1] & ~15u, 0};
    uint32_t e = b;
    while (e < n && offsets[(e + 1) * 2] - c.v0 <= max_v && offsets[(e + 1) * 2 + 1] - c.t0 <= max_t) ++e;
    c.count = e - b;
    c.v1 = offsets[e * 2];
    c.t1 = offsets[e * 2 + 1];
    chunks.push_back(c);
    b = e;
  }
  return chunks;
}

namespace {

// Asks Linux for transparent huge pages over the whole 2 MiB pages inside [data, data + bytes), before
// they are first touched: an output layer is hundreds of megabytes, and faulting it in 4 KiB pages costs
// more than writing it (1 mm body, all tissues: unpacking 2.0 -> 1.6 s). A hint; elsewhere nothing.
// (Not for lavapipe's buffers: its memory is a memfd, shmem, which the hint does not reach.)
void advise_huge_pages(const void* data, size_t bytes) {
#ifdef __linux__
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  const uintptr_t lo = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t hi = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);  // a hint: failure is harmless
#else
  (void)data;
  (void)bytes;
#endif
}

// Copies [first, last) into v in one pass (no zero fill first), its storage in huge pages.
template <class T>
void copy_into(std::vector<T>& v, const T* first, const T* last) {
  v.reserve(size_t(last - first));
  advise_huge_pages(v.data(), v.capacity() * sizeof(T));
  v.assign(first, last);
}

}  // namespace

Result<MeshSet> mc_unpack(const McPairs& pairs, const std::vector<uint32_t>& offsets, const gpu::Buffer& positions,
                          const gpu::Buffer& normals, const gpu::Buffer& triangles, const LabelVolume& volume,
                          bool skin) {
  const auto* gp = static_cast<const glm::vec3*>(positions.mapped());
  const auto* gn = static_cast<const glm::vec3*>(normals.mapped());
  const auto* gi = static_cast<const uint32_t*>(triangles.mapped());
  struct Range {
    uint8_t label;
    uint64_t v0, v1, t0, t1;
  };
  std::vector<Range> ranges;
  for (uint32_t l = 0; l < 256; ++l) {
    const uint32_t p0 = pairs.label_first[l], p1 = pairs.label_first[l + 1];
    if (p0 == p1 || offsets[size_t(p1) * 2] == offsets[size_t(p0) * 2]) continue;  // no vertices, no triangles
    ranges.push_back({uint8_t(l), offsets[size_t(p0) * 2], offsets[size_t(p1) * 2], offsets[size_t(p0) * 2 + 1],
                      offsets[size_t(p1) * 2 + 1]});
  }
  MeshSet set;
  set.voxel_mm = volume.voxel_mm();
  set.layers.resize(ranges.size());
  std::atomic<bool> broken{false};
  // Three copies per layer (positions, normals, indices), in parallel.
  tbb::parallel_for(size_t(0), ranges.size() * 3, [&](size_t job) {
    const Range& r = ranges[job / 3];
    SurfaceMesh& m = set.layers[job / 3];
    if (job % 3 == 0) copy_into(m.positions_mm, gp + r.v0, gp + r.v1);
    if (job % 3 == 1) copy_into(m.normals, gn + r.v0, gn + r.v1);
    if (job % 3 == 2) {
      copy_into(m.indices, gi + r.t0 * 3, gi + r.t1 * 3);
      const uint32_t nv = uint32_t(r.v1 - r.v0);
      uint32_t worst = 0;
      for (uint32_t i : m.indices) worst = std::max(worst, i);
      if (worst >= nv) broken = true;
    }
  });
  for (size_t i = 0; i < ranges.size(); ++i) set.layers[i].label = skin ? kSkinLayer : ranges[i].label;
  if (broken) return fail(ErrorCode::Internal, "marching cubes (GPU): a triangle refers to a vertex outside its layer");
  name_layers(set, volume.tissues());
  return set;
}

}  // namespace sonovox::mesh_internal
