#include "volume/label_grid.h"

#include "sonovox/host_memory.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <optional>
#include <type_traits>
#include <memory>
#include <mutex>
#include <vector>

#include <glm/common.hpp>
#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace sonovox {

namespace volume_internal {

void ensure_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] {
    openvdb::initialize();
    if (!LabelGrid::isRegistered()) LabelGrid::registerGrid();
  });
}

openvdb::math::Transform::Ptr make_transform(double voxel_mm, const glm::dvec3& origin_mm) {
  auto xf = openvdb::math::Transform::createLinearTransform(voxel_mm);
  xf->postTranslate(openvdb::Vec3d(origin_mm.x, origin_mm.y, origin_mm.z));
  return xf;
}

LabelVolume adopt(LabelGrid::Ptr grid, TissueTable tissues, VolumeMetadata meta) {
  LabelVolume v;
  LabelVolume::Impl& impl = GridAccess::of(v);
  impl.grid = std::move(grid);
  impl.tissues = std::move(tissues);
  impl.meta = std::move(meta);
  return v;
}

}  // namespace volume_internal

namespace {

constexpr int kLeafDim = LabelLeaf::DIM;  // 8

// The leaves and uniform leaf-sized tiles of one slab of 8 slices, built by one task.
struct SlabNodes {
  std::vector<std::unique_ptr<LabelLeaf>> leaves;
  std::vector<std::pair<openvdb::Coord, uint8_t>> tiles;
};

// Splits an 8-slice slab (z-major, then y, then x) into 8^3 leaves; uniform non-zero blocks become tiles,
// all-air blocks are skipped.
void slab_to_nodes(const std::vector<uint8_t>& slab, int width, int height, int k0, SlabNodes& out) {
  const size_t plane = size_t(width) * height;
  uint8_t block[LabelLeaf::SIZE];
  for (int y0 = 0; y0 < height; y0 += kLeafDim) {
    for (int x0 = 0; x0 < width; x0 += kLeafDim) {
      bool any = false, uniform = true;
      const uint8_t first = slab[size_t(y0) * width + x0];
      // Leaf offset order is x-major: offset = x*64 + y*8 + z.
      for (int x = 0; x < kLeafDim; ++x) {
        for (int y = 0; y < kLeafDim; ++y) {
          for (int z = 0; z < kLeafDim; ++z) {
            const int gx = x0 + x, gy = y0 + y;
            const uint8_t v = (gx < width && gy < height) ? slab[z * plane + size_t(gy) * width + gx] : 0;
            block[(x << 6) | (y << 3) | z] = v;
            any |= v != 0;
            uniform &= v == first;
          }
        }
      }
      if (!any) continue;
      const openvdb::Coord origin(x0, y0, k0);
      if (uniform) {
        out.tiles.emplace_back(origin, first);
        continue;
      }
      auto leaf = std::make_unique<LabelLeaf>(origin, uint8_t(0), false);
      uint8_t* data = leaf->buffer().data();
      std::copy(block, block + LabelLeaf::SIZE, data);
      auto& mask = leaf->getValueMask();
      for (openvdb::Index i = 0; i < LabelLeaf::SIZE; ++i) {
        if (block[i]) mask.setOn(i);
      }
      out.leaves.push_back(std::move(leaf));
    }
  }
}

}  // namespace

LabelVolume::LabelVolume() : impl_(std::make_unique<Impl>()) {
  volume_internal::ensure_openvdb();
  impl_->grid = LabelGrid::create(uint8_t(0));
}
LabelVolume::~LabelVolume() = default;
LabelVolume::LabelVolume(LabelVolume&&) noexcept = default;
LabelVolume& LabelVolume::operator=(LabelVolume&&) noexcept = default;

LabelVolume LabelVolume::clone() const {
  return volume_internal::adopt(impl_->grid->deepCopy(), impl_->tissues, impl_->meta);
}

Result<LabelVolume> LabelVolume::from_slices(const SliceStackGeometry& g, const SliceFillFn& fill,
                                             const ProgressFn& progress) {
  if (g.width <= 0 || g.height <= 0 || g.slices <= 0) {
    return fail(ErrorCode::InvalidArgument, "slice stack size must be positive, got ", g.width, " x ",
                g.height, " x ", g.slices, " voxels");
  }
  if (!(g.voxel_mm > 0.0) || !std::isfinite(g.voxel_mm)) {
    return fail(ErrorCode::InvalidArgument, "voxel size must be a positive number of mm, got ", g.voxel_mm);
  }
  volume_internal::ensure_openvdb();
  const int slabs = (g.slices + kLeafDim - 1) / kLeafDim;
  {
    // Each worker thread holds a slab of 8 slices; refuse a stack whose slabs alone exceed the host's
    // memory before allocating anything (a forged PNG header, an absurd size).
    const int threads = std::max(1, std::min(tbb::this_task_arena::max_concurrency(), slabs));
    const double need = double(g.width) * double(g.height) * kLeafDim * threads;
    const uint64_t avail = host_memory_available();
    if (need > double(avail)) {
      return fail(ErrorCode::OutOfMemory, "slice stack of ", g.width, " x ", g.height, " x ", g.slices,
                  " voxels needs ", format_gib(uint64_t(std::min(need, 1.8e19))), " of working memory (", kLeafDim,
                  " slices per thread x ", threads, " threads), more than the ", format_gib(avail),
                  " of memory available");
    }
  }
  std::vector<SlabNodes> nodes(slabs);
  std::mutex err_mutex;
  int err_k = INT32_MAX;
  std::optional<Error> first_error;
  // Slabs at or after the earliest failing one are skipped; earlier ones still run, so the error returned
  // is the one of the lowest failing slice, whatever order the threads reach them in.
  std::atomic<int> stop_slab{INT32_MAX};
  std::atomic<int> done{0};
  std::mutex progress_mutex;

  tbb::enumerable_thread_specific<std::vector<uint8_t>> slab_buffers;
  tbb::parallel_for(tbb::blocked_range<int>(0, slabs, 1), [&](const tbb::blocked_range<int>& r) {
    auto& slab = slab_buffers.local();
    const size_t plane = size_t(g.width) * g.height;
    slab.assign(plane * kLeafDim, 0);
    for (int s = r.begin(); s != r.end() && s < stop_slab.load(std::memory_order_relaxed); ++s) {
      const int k0 = s * kLeafDim;
      const int nk = std::min(kLeafDim, g.slices - k0);
      std::fill(slab.begin() + nk * plane, slab.end(), uint8_t(0));
      for (int z = 0; z < nk; ++z) {
        Status st = fill(k0 + z, slab.data() + z * plane);
        if (!st) {
          std::lock_guard lock(err_mutex);
          if (k0 + z < err_k) {
            err_k = k0 + z;
            first_error = st.error();
          }
          if (s < stop_slab.load()) stop_slab = s;
          return;
        }
      }
      slab_to_nodes(slab, g.width, g.height, k0, nodes[s]);
      const int d = done.fetch_add(nk) + nk;
      if (progress) {
        std::lock_guard lock(progress_mutex);
        progress(d, g.slices);
      }
    }
  });
  if (first_error) return *first_error;  // the SlabNodes free every leaf built so far

  auto grid = LabelGrid::create(uint8_t(0));
  grid->setTransform(volume_internal::make_transform(g.voxel_mm, g.origin_mm));
  grid->setGridClass(openvdb::GRID_UNKNOWN);
  grid->setName("labels");
  auto& tree = grid->tree();
  for (auto& slab : nodes) {
    for (auto& leaf : slab.leaves) tree.addLeaf(leaf.release());
    for (auto& [origin, value] : slab.tiles) tree.addTile(1, origin, value, true);
  }
  tree.prune();  // merges uniform 16^3 / 32^3 regions into coarser tiles
  return volume_internal::adopt(std::move(grid), TissueTable{}, VolumeMetadata{});
}

double LabelVolume::voxel_mm() const { return impl_->grid->voxelSize()[0]; }

glm::dvec3 LabelVolume::origin_mm() const {
  const auto p = impl_->grid->indexToWorld(openvdb::Vec3d(0, 0, 0));
  return {p.x(), p.y(), p.z()};
}

glm::dvec3 LabelVolume::index_to_world(const glm::dvec3& ijk) const {
  const auto p = impl_->grid->indexToWorld(openvdb::Vec3d(ijk.x, ijk.y, ijk.z));
  return {p.x(), p.y(), p.z()};
}

glm::dvec3 LabelVolume::world_to_index(const glm::dvec3& p_mm) const {
  const auto p = impl_->grid->worldToIndex(openvdb::Vec3d(p_mm.x, p_mm.y, p_mm.z));
  return {p.x(), p.y(), p.z()};
}

uint8_t LabelVolume::label_at(const glm::ivec3& ijk) const {
  return impl_->grid->tree().getValue(openvdb::Coord(ijk.x, ijk.y, ijk.z));
}

uint8_t LabelVolume::label_at_world(const glm::dvec3& p_mm) const {
  const glm::dvec3 ijk = glm::floor(world_to_index(p_mm) + 0.5);
  // Far outside any grid (or not a number): air. Converting such an index to int is undefined behaviour
  // (fuzz_capi, docs/RELIABILITY.md finding 10: svx_body_label_at at 6.9e178 mm).
  constexpr double kFar = double(1 << 30);
  if (!(std::abs(ijk.x) < kFar && std::abs(ijk.y) < kFar && std::abs(ijk.z) < kFar)) return 0;
  return label_at(glm::ivec3(ijk));
}

void LabelVolume::read_box(const IndexBox& box, uint8_t* out) const {
  if (box.empty()) return;
  const glm::ivec3 d = box.dims();
  const LabelTree& tree = impl_->grid->tree();
  tbb::parallel_for(tbb::blocked_range<int>(0, d.z), [&](const tbb::blocked_range<int>& zr) {
    openvdb::tree::ValueAccessor<const LabelTree> acc(tree);
    for (int z = zr.begin(); z < zr.end(); ++z)
      for (int y = 0; y < d.y; ++y) {
        uint8_t* row = out + size_t(d.x) * (size_t(y) + size_t(d.y) * size_t(z));
        for (int x = 0; x < d.x; ++x)
          row[x] = acc.getValue(openvdb::Coord(box.min.x + x, box.min.y + y, box.min.z + z));
      }
  });
}

struct LabelVolume::Reader::Impl {
  openvdb::tree::ValueAccessor<const LabelTree> acc;
};
LabelVolume::Reader::Reader(const LabelVolume& volume)
    : impl_(std::make_unique<Impl>(Impl{openvdb::tree::ValueAccessor<const LabelTree>(volume_internal::GridAccess::of(volume).grid->tree())})) {}
LabelVolume::Reader::Reader(Reader&&) noexcept = default;
LabelVolume::Reader::~Reader() = default;
uint8_t LabelVolume::Reader::at(const glm::ivec3& ijk) {
  uint8_t v = 0;
  return impl_->acc.probeValue(openvdb::Coord(ijk.x, ijk.y, ijk.z), v) ? v : uint8_t(0);
}

IndexBox LabelVolume::active_bbox() const {
  openvdb::CoordBBox box;
  if (!impl_->grid->tree().evalActiveVoxelBoundingBox(box)) return {};
  return {{box.min().x(), box.min().y(), box.min().z()}, {box.max().x(), box.max().y(), box.max().z()}};
}

uint64_t LabelVolume::active_voxels() const { return impl_->grid->tree().activeVoxelCount(); }

std::array<uint64_t, 256> LabelVolume::label_histogram() const {
  using Hist = std::array<uint64_t, 256>;
  const auto& tree = impl_->grid->tree();
  tbb::enumerable_thread_specific<Hist> per_thread([] { return Hist{}; });
  openvdb::tree::LeafManager<const LabelTree> leaves(tree);
  tbb::parallel_for(leaves.leafRange(), [&](const auto& range) {
    Hist& h = per_thread.local();
    for (auto leaf = range.begin(); leaf; ++leaf) {
      const uint8_t* data = leaf->buffer().data();
      for (auto it = leaf->getValueMask().beginOn(); it; ++it) ++h[data[it.pos()]];
    }
  });
  Hist total{};
  for (const Hist& h : per_thread) {
    for (int i = 0; i < 256; ++i) total[i] += h[i];
  }
  // Active tiles above the leaf level (uniform blocks).
  auto it = tree.cbeginValueOn();
  it.setMaxDepth(LabelTree::ValueOnCIter::LEAF_DEPTH - 1);
  for (; it; ++it) total[*it] += it.getVoxelCount();
  total[0] = 0;
  return total;
}

uint64_t LabelVolume::memory_bytes() const { return impl_->grid->memUsage(); }
uint64_t LabelVolume::leaf_count() const { return impl_->grid->tree().leafCount(); }

// A leaf's active mask is one array of eight words (NodeMask<3>'s only member): the view points at it.
using LeafMask = LabelLeaf::NodeMaskType;
static_assert(sizeof(LeafMask) == 8 * sizeof(uint64_t) && std::is_standard_layout_v<LeafMask>);

std::vector<LabelLeafView> LabelVolume::leaves() const {
  const LabelTree& tree = impl_->grid->tree();
  std::vector<LabelLeafView> out;
  out.reserve(tree.leafCount());
  for (auto it = tree.cbeginLeaf(); it; ++it) {
    const openvdb::Coord o = it->origin();
    out.push_back({{o.x(), o.y(), o.z()}, it->buffer().data(), reinterpret_cast<const uint64_t*>(&it->getValueMask())});
  }
  return out;
}

std::vector<LabelTileView> LabelVolume::tiles() const {
  std::vector<LabelTileView> out;
  auto it = impl_->grid->tree().cbeginValueOn();
  it.setMaxDepth(LabelTree::ValueOnCIter::LEAF_DEPTH - 1);
  for (; it; ++it) {
    if (!it.isTileValue()) continue;
    openvdb::CoordBBox box;
    it.getBoundingBox(box);
    out.push_back({{box.min().x(), box.min().y(), box.min().z()}, box.dim().x(), *it});
  }
  return out;
}

const TissueTable& LabelVolume::tissues() const { return impl_->tissues; }
void LabelVolume::set_tissues(TissueTable table) { impl_->tissues = std::move(table); }
const VolumeMetadata& LabelVolume::metadata() const { return impl_->meta; }
void LabelVolume::set_metadata(VolumeMetadata meta) { impl_->meta = std::move(meta); }

}  // namespace sonovox
