#include "sonovox/volume/nano_grid.h"

#include <cstring>

#include <nanovdb/util/OpenToNanoVDB.h>

#include "volume/label_grid.h"

namespace sonovox {

namespace {
using Int16Tree = openvdb::tree::Tree4<int16_t, 5, 4, 3>::Type;
using Int16Grid = openvdb::Grid<Int16Tree>;
// PNanoVDB in GLSL addresses the buffer with 32-bit byte offsets.
constexpr uint64_t kMaxNanoBytes = 0xFFFFFFF0ull;
}  // namespace

Result<NanoLabelGrid> make_nano_grid(const LabelVolume& volume) {
  const LabelGrid& labels = *volume_internal::GridAccess::of(volume).grid;
  try {
    // Value-converting deep copy: same topology, tiles and active states, int16 values.
    auto tree = std::make_shared<Int16Tree>(labels.tree());
    auto grid = Int16Grid::create(tree);
    grid->setTransform(labels.transform().copy());
    grid->setName("labels");
    auto handle = nanovdb::openToNanoVDB<nanovdb::HostBuffer, Int16Tree, int16_t>(
        *grid, nanovdb::StatsMode::BBox, nanovdb::ChecksumMode::Disable);
    const uint64_t bytes = handle.size();
    if (bytes > kMaxNanoBytes) {
      return fail(ErrorCode::OutOfMemory, "NanoVDB grid of ", bytes, " bytes exceeds the 4 GiB that PNanoVDB's "
                  "32-bit addressing reaches; use a coarser voxel size");
    }
    NanoLabelGrid out;
    out.byte_size = bytes;
    out.words.assign((bytes + 3) / 4, 0u);
    std::memcpy(out.words.data(), handle.data(), bytes);
    out.voxel_mm = volume.voxel_mm();
    out.origin_mm = volume.origin_mm();
    return out;
  } catch (const std::bad_alloc&) {
    return fail(ErrorCode::OutOfMemory, "out of host memory while building the NanoVDB grid");
  }
}

uint8_t NanoLabelGrid::label_at(const glm::ivec3& ijk) const {
  const auto* grid = reinterpret_cast<const nanovdb::NanoGrid<int16_t>*>(words.data());
  return uint8_t(grid->tree().getValue(nanovdb::Coord(ijk.x, ijk.y, ijk.z)));
}

}  // namespace sonovox
