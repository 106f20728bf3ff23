#pragma once
// The GPU representation of a LabelVolume: a NanoVDB grid, read in GLSL through PNanoVDB
// (shaders/nano_labels.glsl). NanoVDB 10 has no uint8 grid, so labels are stored as an Int16 grid.
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "sonovox/result.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

struct NanoLabelGrid {
  std::vector<uint32_t> words;  // the NanoVDB buffer, padded to whole 32-bit words (PNanoVDB reads uints)
  uint64_t byte_size = 0;       // NanoVDB's own size in bytes
  double voxel_mm = 1.0;
  glm::dvec3 origin_mm{0.0};
  // CPU read of the same buffer through NanoVDB's accessor (the reference for GPU tests).
  uint8_t label_at(const glm::ivec3& ijk) const;
};

Result<NanoLabelGrid> make_nano_grid(const LabelVolume& volume);

}  // namespace sonovox
