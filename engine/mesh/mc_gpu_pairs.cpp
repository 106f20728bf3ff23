// The CPU side of the GPU marching cubes (engine/mesh/mc_gpu_internal.h): pair lists and the case
// table. Pairs come label by label, so a layer is one contiguous run of vertices and triangles
// (mc_gpu_output.cpp writes or copies them per layer, without a remap).
#include <algorithm>
#include <bit>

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
  std::vector<uint32_t> words(gpu::shader::kMcTableEdges + 256 * 2, 0u);
  for (int m = 0; m < 256; ++m) {
    const int n = t.triangle_count[size_t(m)];
    SVX_CHECK(n <= 5, "marching-cubes case ", m, " has ", n, " triangles; the GPU table packs 5 at most");
    words[size_t(m)] = uint32_t(n);
    uint64_t packed = uint64_t(n) << 60;
    for (int k = 0; k < n * 3; ++k) packed |= uint64_t(t.edges[size_t(m)][size_t(k)] & 15u) << (4 * k);
    words[gpu::shader::kMcTableEdges + size_t(m) * 2] = uint32_t(packed);
    words[gpu::shader::kMcTableEdges + size_t(m) * 2 + 1] = uint32_t(packed >> 32);
  }
  return words;
}

}  // namespace sonovox::mesh_internal
