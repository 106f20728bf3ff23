#pragma once
// Anatomical landmarks computed from the labels alone, so an exercise's target plane follows whatever body
// carries AustinMan's labels (the phantom, AustinMan at any voxel size): where a tissue is (centroid,
// principal axes and spreads, volume), its connected pieces (left vs right kidney), and the surface between
// two tissues (the hepatorenal recess: liver against kidney). Rest-pose coordinates, mm; a posed body maps
// them through the rig like any other rest point.
//
//   auto kidneys = tissue_components(body, 88);           // largest first
//   auto recess = tissue_interface(body, 108, 88, 20.0);  // the liver's face toward the kidney, gap <= 20 mm
#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "sonovox/result.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

// The voxels of one tissue (or of one connected piece of it) as a solid: moments of the voxel centres.
struct TissueShape {
  uint8_t label = 0;
  uint64_t voxels = 0;
  double volume_ml = 0.0;
  glm::dvec3 centroid_mm{0.0};
  // Principal axes (unit), the largest spread first; each points to the positive side of its largest
  // component, so the signs are the same on every body.
  std::array<glm::dvec3, 3> axes{};
  glm::dvec3 sigma_mm{0.0};  // standard deviation of the voxel centres along each axis
  IndexBox box;              // voxel bounding box
};

// The surface where tissue `a` faces tissue `b` across at most a gap: every unit face of a voxel of `a` whose
// straight line along the face's normal reaches a voxel of `b` within `max_gap_mm` through tissues other
// than `a` and not through air (0: the two touch). Across a gap of thickness t a face along axis i sees
// the other side only when t / |n_i| <= max_gap_mm, so a generous max_gap_mm keeps the normal unbiased. Organs rarely touch in the labels — fat or a fluid space lies between the
// liver and the kidney — so the hepatorenal recess is the liver's face toward the kidney across a gap.
struct TissueInterface {
  uint8_t a = 0, b = 0;
  uint64_t faces = 0;
  double area_mm2 = 0.0;        // faces x voxel^2 (a staircase: an oblique plane counts |nx|+|ny|+|nz| times)
  double mean_gap_mm = 0.0;     // the faces' mean distance to `b`
  glm::dvec3 centroid_mm{0.0};  // mean of the points halfway across each face's gap
  glm::dvec3 normal{0.0};       // mean face normal from `a` toward `b`, unit; zero when they cancel
};

struct LandmarkOptions {
  uint64_t min_voxels = 1;             // tissue_components drops smaller pieces
  uint64_t max_box_voxels = 1ull << 26;  // a tissue's bounding box is read densely; a larger one is refused
};

// All voxels of `label` together. NotFound when the body has none of it.
Result<TissueShape> tissue_shape(const LabelVolume& body, uint8_t label, const LandmarkOptions& options = {});
// The 26-connected pieces of `label` with at least options.min_voxels voxels, largest first.
Result<std::vector<TissueShape>> tissue_components(const LabelVolume& body, uint8_t label,
                                                   const LandmarkOptions& options = {});
// NotFound when `a` is absent or no face of it sees `b` within max_gap_mm.
Result<TissueInterface> tissue_interface(const LabelVolume& body, uint8_t a, uint8_t b, double max_gap_mm = 0.0,
                                         const LandmarkOptions& options = {});

}  // namespace sonovox
