#pragma once
// Planar slices through a label volume in any orientation (the seed's "slice in any orientation, not only
// horizontal"): nearest label at each pixel centre. The posed-body mapping (engine/rig) plugs in as a
// point transform from plane space to rest space.
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include "sonovox/result.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

struct SliceDesc {
  glm::dvec3 origin_mm{0.0};      // image centre
  glm::dvec3 normal{1, 0, 0};     // plane normal (need not be unit)
  glm::dvec3 up{0, 0, 1};         // toward the top of the image; projected into the plane
  int width_px = 256;
  int height_px = 256;
  double pixel_mm = 1.0;
};

struct LabelImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> labels;  // row-major, row 0 at the top
};

// Maps a point of the plane (posed space) to the rest-pose point to sample; identity when empty.
using PointMapFn = std::function<glm::dvec3(const glm::dvec3&)>;

// Validates the description (finite values, non-zero normal, up not parallel to the normal, sizes).
Status validate(const SliceDesc& desc);
Result<LabelImage> sample_slice(const LabelVolume& volume, const SliceDesc& desc, const PointMapFn& map = {});
// The table's display colours (RGB, row-major); unknown labels magenta.
std::vector<uint8_t> colorize(const LabelImage& image, const TissueTable& table);

}  // namespace sonovox
