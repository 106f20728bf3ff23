#pragma once
// LabelVolume: the body as a sparse OpenVDB grid of uint8 tissue labels (Tree4<uint8_t,5,4,3>),
// background 0 = external air, voxel size and world transform in mm. Uniform 8^3 blocks are stored as
// tiles. This header keeps OpenVDB out of its includers: other stages walk the storage through leaves() and
// tiles() below; only engine/volume (engine/volume/label_grid.h) sees the OpenVDB grid.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "sonovox/result.h"
#include "sonovox/volume/tissue_table.h"

namespace sonovox {

struct IndexBox {
  glm::ivec3 min{0};  // inclusive
  glm::ivec3 max{-1};  // inclusive; empty when any max < min
  bool empty() const { return max.x < min.x || max.y < min.y || max.z < min.z; }
  glm::ivec3 dims() const { return empty() ? glm::ivec3(0) : max - min + 1; }
};

// How a stack of slices maps to the world: voxel (i, j, k) has its centre at origin_mm + voxel_mm*(i,j,k).
struct SliceStackGeometry {
  int width = 0;     // voxels along x (image columns)
  int height = 0;    // voxels along y (image rows)
  int slices = 0;    // voxels along z
  double voxel_mm = 1.0;
  glm::dvec3 origin_mm{0.0};
};

// Progress report: done out of total units (slices); called from one thread at a time.
using ProgressFn = std::function<void(int done, int total)>;

struct VolumeMetadata {
  std::string source;      // e.g. "AustinMan v2.6 PNG stack ../shared/austinman/1mm" or "phantom"
  std::string provenance;  // how it was made: program, version, date, parameters
};

// One leaf of the grid: an 8^3 block stored voxel by voxel. Offsets are OpenVDB's, x slowest:
// offset(x, y, z) = x << 6 | y << 3 | z for leaf-local x, y, z in [0, 8). An inactive voxel is air (0).
struct LabelLeafView {
  glm::ivec3 origin{0};             // index of leaf-local voxel (0, 0, 0); a multiple of 8
  const uint8_t* labels = nullptr;  // 512 labels by offset (inactive ones may hold anything)
  const uint64_t* active = nullptr; // 8 words of the active mask, bit `offset`

  static constexpr int offset(int x, int y, int z) { return (x << 6) | (y << 3) | z; }
  bool is_active(int off) const { return ((active[off >> 6] >> (off & 63)) & 1u) != 0; }
  uint8_t at(int off) const { return is_active(off) ? labels[off] : uint8_t(0); }
  bool all_active() const {
    for (int w = 0; w < 8; ++w)
      if (active[w] != ~uint64_t(0)) return false;
    return true;
  }
  bool none_active() const {
    for (int w = 0; w < 8; ++w)
      if (active[w] != 0) return false;
    return true;
  }
};

// An active tile: a uniform cube of `size`^3 voxels stored as one label (size 8, 128 or 4096 in this tree).
struct LabelTileView {
  glm::ivec3 min{0};  // its first voxel
  int size = 0;
  uint8_t label = 0;
};

namespace volume_internal {
struct GridAccess;  // engine/volume/label_grid.h: the OpenVDB grid, for engine/volume and its tests
}

class LabelVolume {
 public:
  struct Impl;

  LabelVolume();
  ~LabelVolume();
  LabelVolume(LabelVolume&&) noexcept;
  LabelVolume& operator=(LabelVolume&&) noexcept;
  LabelVolume(const LabelVolume&) = delete;
  LabelVolume& operator=(const LabelVolume&) = delete;
  LabelVolume clone() const;

  // Builds a grid from a stack of slices. `fill(k, out)` writes width*height labels of slice k
  // (row-major, x fastest) and returns an error to abort; it is called concurrently for different k.
  // On error nothing is kept and the first error (lowest k) is returned.
  using SliceFillFn = std::function<Status(int k, uint8_t* out)>;
  static Result<LabelVolume> from_slices(const SliceStackGeometry& geometry, const SliceFillFn& fill,
                                         const ProgressFn& progress = {});

  double voxel_mm() const;
  glm::dvec3 origin_mm() const;  // world position of the centre of voxel (0,0,0)
  glm::dvec3 index_to_world(const glm::dvec3& ijk) const;
  glm::dvec3 world_to_index(const glm::dvec3& p_mm) const;

  uint8_t label_at(const glm::ivec3& ijk) const;          // 0 outside the grid's data
  uint8_t label_at_world(const glm::dvec3& p_mm) const;   // nearest voxel centre
  IndexBox active_bbox() const;                           // bounding box of non-zero voxels
  // The labels of every voxel of `box` into out[x + w*(y + h*z)] (box-relative; w, h = box.dims()),
  // read in parallel. `out` holds at least w*h*d bytes.
  void read_box(const IndexBox& box, uint8_t* out) const;
  // Cached point reads for one thread (much faster than label_at for nearby points); the volume must
  // outlive it and not change meanwhile.
  class Reader {
   public:
    explicit Reader(const LabelVolume& volume);
    Reader(Reader&&) noexcept;
    ~Reader();
    uint8_t at(const glm::ivec3& ijk);  // 0 outside the grid's data and where inactive
   private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
  };
  uint64_t active_voxels() const;                         // voxels with a non-zero label
  std::array<uint64_t, 256> label_histogram() const;      // active voxel count per label (0 unused)
  uint64_t memory_bytes() const;                          // the grid's own memory (OpenVDB memUsage)
  uint64_t leaf_count() const;
  // The storage, for stages that walk it (meshing, the rig's fields): every leaf, and every active tile,
  // each in the tree's order. Leaves and active tiles hold every non-zero voxel exactly once. The views
  // point into the volume: valid while it lives and is not changed.
  std::vector<LabelLeafView> leaves() const;
  std::vector<LabelTileView> tiles() const;

  const TissueTable& tissues() const;
  void set_tissues(TissueTable table);
  const VolumeMetadata& metadata() const;
  void set_metadata(VolumeMetadata meta);

 private:
  friend struct volume_internal::GridAccess;
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }
  std::unique_ptr<Impl> impl_;
};

}  // namespace sonovox
