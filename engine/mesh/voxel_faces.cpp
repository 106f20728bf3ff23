// Exposed voxel faces over the sparse tree: every leaf (its 8 slices per facing, neighbours across the
// leaf's sides read from the six face-neighbour leaves or tiles) and every tile (only its boundary
// slices). Interior faces of a tile are never visited: the cost follows the surface.
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "mesh/mesh_internal.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox::mesh_internal {

namespace {

constexpr uint16_t kNoFace = 0xFFFF;

// The layer a face of a voxel labelled `v` against a neighbour `n` belongs to, or kNoFace.
uint16_t face_layer(uint8_t v, uint8_t n, const McMode& mode) {
  if (v == 0 || v == n) return kNoFace;
  if (mode.skin) return n == 0 ? uint16_t(kSkinLayer) : kNoFace;
  return mode.wanted[v] ? uint16_t(v) : kNoFace;
}

// The two axes other than `a`, in increasing order.
void other_axes(int a, int& p, int& q) {
  p = a == 0 ? 1 : 0;
  q = a == 2 ? 1 : 2;
}

struct Region {
  glm::ivec3 lo;
  int size;                      // 8 for a leaf, the tile's edge otherwise
  LabelLeafView leaf;            // leaf.labels == nullptr: a tile of value `value`
  uint8_t value;
  bool is_leaf() const { return leaf.labels != nullptr; }
};

// One mask of faces: voxels with coordinate `w` along axis `a`, facing `positive` side; cell (i, j) is the
// voxel lo + i along p, lo + j along q.
struct MaskInfo {
  int a, w;
  bool positive;
  glm::ivec3 lo;  // p and q origin (a component unused)
  int size;
};

uint8_t leaf_value(const LabelLeafView& leaf, const glm::ivec3& local) {
  return leaf.at(LabelLeafView::offset(local.x, local.y, local.z));
}

// Calls fn(info, mask) for every mask of `region` that can hold a face; `reader` reads across its sides.
template <class Fn>
void region_masks(const Region& r, LabelVolume::Reader& reader, const McMode& mode, std::vector<uint16_t>& mask,
                  Fn&& fn) {
  const int s = r.size;
  mask.resize(size_t(s) * size_t(s));
  for (int a = 0; a < 3; ++a) {
    int p, q;
    other_axes(a, p, q);
    for (int positive = 0; positive < 2; ++positive) {
      const int step = positive ? 1 : -1;
      // A tile only has faces on its boundary slice; a leaf on each of its slices.
      const int w0 = r.is_leaf() ? 0 : (positive ? s - 1 : 0), w1 = r.is_leaf() ? s - 1 : w0;
      for (int w = w0; w <= w1; ++w) {
        bool any = false;
        for (int j = 0; j < s; ++j) {
          for (int i = 0; i < s; ++i) {
            glm::ivec3 local(0);
            local[a] = w;
            local[p] = i;
            local[q] = j;
            const uint8_t v = r.is_leaf() ? leaf_value(r.leaf, local) : r.value;
            glm::ivec3 nb = local;
            nb[a] += step;
            uint8_t n;
            if (r.is_leaf() && nb[a] >= 0 && nb[a] < 8) {
              n = leaf_value(r.leaf, nb);
            } else {
              n = reader.at(r.lo + nb);
            }
            const uint16_t layer = face_layer(v, n, mode);
            mask[size_t(j) * size_t(s) + size_t(i)] = layer;
            any |= layer != kNoFace;
          }
        }
        if (!any) continue;
        MaskInfo info{a, r.lo[a] + w, positive == 1, r.lo, s};
        fn(info, mask);
      }
    }
  }
}

std::vector<Region> regions_of(const LabelVolume& volume, const McMode& mode) {
  std::vector<Region> regions;
  const std::vector<LabelLeafView> leaves = volume.leaves();
  regions.reserve(leaves.size());
  for (const LabelLeafView& leaf : leaves) regions.push_back({leaf.origin, 8, leaf, 0});
  for (const LabelTileView& t : volume.tiles()) {
    if (t.label == 0 || (!mode.skin && !mode.wanted[t.label])) continue;
    regions.push_back({t.min, t.size, LabelLeafView{}, t.label});
  }
  return regions;
}

}  // namespace

void greedy_rectangles(std::vector<uint16_t>& mask, int size,
                       const std::function<void(int, int, int, int, uint16_t)>& out) {
  const size_t s = size_t(size);
  for (size_t j = 0; j < s; ++j) {
    for (size_t i = 0; i < s;) {
      const uint16_t id = mask[j * s + i];
      if (id == kNoFace) { ++i; continue; }
      size_t w = 1;
      while (i + w < s && mask[j * s + i + w] == id) ++w;
      size_t h = 1;
      for (; j + h < s; ++h) {
        bool row = true;
        for (size_t k = 0; k < w && row; ++k) row = mask[(j + h) * s + i + k] == id;
        if (!row) break;
      }
      for (size_t jj = j; jj < j + h; ++jj)
        for (size_t k = 0; k < w; ++k) mask[jj * s + i + k] = kNoFace;
      out(int(i), int(j), int(w), int(h), id);
      i += w;
    }
  }
}

std::vector<FaceRect> exposed_faces(const LabelVolume& volume, const McMode& mode, bool merge) {
  const std::vector<Region> regions = regions_of(volume, mode);
  std::vector<std::vector<FaceRect>> per_region(regions.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, regions.size(), 256), [&](const tbb::blocked_range<size_t>& rr) {
    LabelVolume::Reader reader(volume);
    std::vector<uint16_t> mask;
    for (size_t ri = rr.begin(); ri != rr.end(); ++ri) {
      auto& out = per_region[ri];
      region_masks(regions[ri], reader, mode, mask, [&](const MaskInfo& m, std::vector<uint16_t>& cells) {
        int p, q;
        other_axes(m.a, p, q);
        auto emit = [&](int i, int j, int w, int h, uint16_t id) {
          glm::ivec3 v(0);
          v[m.a] = m.w;
          v[p] = m.lo[p] + i;
          v[q] = m.lo[q] + j;
          out.push_back({v, uint8_t(m.a * 2 + (m.positive ? 1 : 0)), uint8_t(id), uint16_t(w), uint16_t(h)});
        };
        if (merge) {
          greedy_rectangles(cells, m.size, emit);
        } else {
          for (int j = 0; j < m.size; ++j)
            for (int i = 0; i < m.size; ++i)
              if (cells[size_t(j * m.size + i)] != kNoFace) emit(i, j, 1, 1, cells[size_t(j * m.size + i)]);
        }
      });
    }
  });
  size_t total = 0;
  for (const auto& v : per_region) total += v.size();
  std::vector<FaceRect> rects;
  rects.reserve(total);
  for (const auto& v : per_region) rects.insert(rects.end(), v.begin(), v.end());
  return rects;
}

std::array<uint64_t, 256> count_faces(const LabelVolume& volume, const McMode& mode) {
  const std::vector<Region> regions = regions_of(volume, mode);
  tbb::enumerable_thread_specific<std::array<uint64_t, 256>> counts([] { return std::array<uint64_t, 256>{}; });
  tbb::parallel_for(tbb::blocked_range<size_t>(0, regions.size(), 256), [&](const tbb::blocked_range<size_t>& rr) {
    LabelVolume::Reader reader(volume);
    std::vector<uint16_t> mask;
    auto& local = counts.local();
    for (size_t ri = rr.begin(); ri != rr.end(); ++ri) {
      region_masks(regions[ri], reader, mode, mask, [&](const MaskInfo&, std::vector<uint16_t>& cells) {
        for (uint16_t id : cells) {
          if (id != kNoFace) ++local[id];
        }
      });
    }
  });
  std::array<uint64_t, 256> total{};
  for (const auto& c : counts)
    for (int i = 0; i < 256; ++i) total[size_t(i)] += c[size_t(i)];
  return total;
}

}  // namespace sonovox::mesh_internal
