// The sparse label tree as cube blocks for marching cubes (engine/mesh/mesh_internal.h, BrickSet):
// only blocks next to a leaf or across a tile's boundary are listed, so the cost follows the surface.
#include <algorithm>
#include <bit>
#include <cstring>
#include <unordered_map>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "mesh/mesh_internal.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox::mesh_internal {

namespace {

constexpr int64_t kKeyBias = int64_t(1) << 20;
uint64_t block_key(const glm::ivec3& b) {
  return uint64_t(b.x + kKeyBias) | (uint64_t(b.y + kKeyBias) << 21) | (uint64_t(b.z + kKeyBias) << 42);
}
glm::ivec3 key_block(uint64_t k) {
  const uint64_t m = (uint64_t(1) << 21) - 1;
  return {int(int64_t(k & m) - kKeyBias), int(int64_t((k >> 21) & m) - kKeyBias), int(int64_t((k >> 42) & m) - kKeyBias)};
}
// Floor division by 8 of a voxel coordinate.
int block_of(int v) { return v >> 3; }

// Cube blocks whose window [8b, 8b + 8]^3 meets the region [lo, hi] (voxels, inclusive) without lying
// inside it (for a leaf: all eight blocks around it).
void add_shell(const glm::ivec3& lo, const glm::ivec3& hi, bool leaf, std::vector<uint64_t>& keys) {
  const glm::ivec3 b0(block_of(lo.x) - 1, block_of(lo.y) - 1, block_of(lo.z) - 1);
  const glm::ivec3 b1(block_of(hi.x), block_of(hi.y), block_of(hi.z));
  for (int z = b0.z; z <= b1.z; ++z) {
    for (int y = b0.y; y <= b1.y; ++y) {
      for (int x = b0.x; x <= b1.x; ++x) {
        // Inside: window fully in the region (never for a leaf, whose voxels differ).
        const bool inside = !leaf && x * 8 >= lo.x && x * 8 + 8 <= hi.x && y * 8 >= lo.y &&
                            y * 8 + 8 <= hi.y && z * 8 >= lo.z && z * 8 + 8 <= hi.z;
        if (!inside) keys.push_back(block_key({x, y, z}));
      }
    }
  }
}

}  // namespace

static_assert(std::endian::native == std::endian::little, "leaf words pack labels little-endian");

BrickSet build_bricks(const LabelVolume& volume, bool skin, BrickLeaves leaf_storage) {
  BrickSet out;
  out.voxel_mm = volume.voxel_mm();
  out.origin_mm = volume.origin_mm();

  const std::vector<LabelLeafView> leaves = volume.leaves();
  std::unordered_map<uint64_t, uint32_t> leaf_index;
  leaf_index.reserve(leaves.size() * 2);
  std::vector<uint64_t> keys;
  keys.reserve(leaves.size() * 8);
  for (uint32_t i = 0; i < leaves.size(); ++i) {
    const glm::ivec3 o = leaves[i].origin;
    leaf_index.emplace(block_key({block_of(o.x), block_of(o.y), block_of(o.z)}), i);
    add_shell(o, o + 7, true, keys);
  }
  for (const LabelTileView& t : volume.tiles()) add_shell(t.min, t.min + (t.size - 1), false, keys);
  tbb::parallel_sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());

  // Leaf voxels in OpenVDB's order inside a leaf (offset = x << 6 | y << 3 | z), inactive voxels as air.
  out.leaves = uint32_t(leaves.size());
  const bool bits = leaf_storage == BrickLeaves::Bits;
  (bits ? out.leaf_bits : out.leaf_labels).assign(leaves.size() * (bits ? 16 : 128), 0u);
  std::vector<uint8_t> leaf_has_air(leaves.size()), leaf_has_body(leaves.size());
  tbb::parallel_for(size_t(0), leaves.size(), [&](size_t i) {
    const LabelLeafView& leaf = leaves[i];
    const uint8_t* values = leaf.labels;
    if (bits) {  // 32 voxels a word: non-zero values under the active mask
      for (uint32_t w = 0; w < 16; ++w) {
        uint32_t nonzero = 0;
        for (uint32_t b = 0; b < 32; ++b) nonzero |= uint32_t(values[w * 32 + b] != 0) << b;
        out.leaf_bits[i * 16 + w] = nonzero & uint32_t(leaf.active[w / 2] >> (32 * (w % 2)));
      }
    } else if (leaf.all_active()) {  // all active: the bytes as they are (4 labels a word, little-endian)
      std::memcpy(&out.leaf_labels[i * 128], values, 512);
    } else {
      for (uint32_t off = 0; off < 512; ++off) {
        const uint32_t v = leaf.at(int(off));
        out.leaf_labels[i * 128 + off / 4] |= v << ((off & 3) * 8);
      }
    }
    leaf_has_air[i] = !leaf.all_active();
    leaf_has_body[i] = !leaf.none_active();
  });

  // 27 neighbours per candidate; in skin mode drop blocks whose window cannot hold both air and body.
  const size_t n = keys.size();
  std::vector<uint32_t> neighbors(n * 27);
  std::vector<uint8_t> keep(n, 1);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const tbb::blocked_range<size_t>& r) {
    LabelVolume::Reader reader(volume);
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const glm::ivec3 b = key_block(keys[i]);
      bool air = false, body = false;
      for (int k = 0; k < 27; ++k) {
        const glm::ivec3 d(k % 3 - 1, (k / 3) % 3 - 1, k / 9 - 1);
        const glm::ivec3 c = (b + d) * 8;
        const auto it = leaf_index.find(block_key(b + d));
        uint32_t entry;
        bool has_air, has_body;
        if (it != leaf_index.end()) {
          entry = it->second;
          has_air = leaf_has_air[entry];
          has_body = leaf_has_body[entry];
        } else {
          const uint32_t v = reader.at(c);
          entry = kUniformBit | v;
          has_air = v == 0;
          has_body = v != 0;
        }
        neighbors[i * 27 + k] = entry;
        if (d.x >= 0 && d.y >= 0 && d.z >= 0) {  // the eight blocks of the cube window
          air |= has_air;
          body |= has_body;
        }
      }
      keep[i] = !skin || (air && body);
    }
  });
  for (size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    out.blocks.push_back(key_block(keys[i]));
    out.neighbors.insert(out.neighbors.end(), neighbors.begin() + long(i * 27), neighbors.begin() + long(i * 27 + 27));
  }
  // Owners of the edges a block's cubes reach: b + {0,1}^3 among the kept blocks.
  std::vector<uint64_t> kept_keys(out.blocks.size());
  for (size_t i = 0; i < out.blocks.size(); ++i) kept_keys[i] = block_key(out.blocks[i]);
  out.owner_blocks.resize(out.blocks.size() * 8);
  tbb::parallel_for(size_t(0), out.blocks.size(), [&](size_t i) {
    for (int k = 0; k < 8; ++k) {
      const uint64_t key = block_key(out.blocks[i] + glm::ivec3(k & 1, (k >> 1) & 1, (k >> 2) & 1));
      const auto it = std::lower_bound(kept_keys.begin(), kept_keys.end(), key);
      out.owner_blocks[i * 8 + k] = (it != kept_keys.end() && *it == key) ? uint32_t(it - kept_keys.begin()) : UINT32_MAX;
    }
  });
  return out;
}

}  // namespace sonovox::mesh_internal
