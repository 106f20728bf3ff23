#pragma once
// The built-in procedural phantom: a deterministic, recognisably human body (skin, fat, muscle, a
// skeleton, lungs, heart, liver, kidneys, spleen, aorta, bladder) labelled with AustinMan's gray values.
// Frame: +x anterior, +y toward the body's left, +z toward the head; soles at z = 0, centred on x = y = 0.
#include <cstdint>

#include <glm/vec3.hpp>

#include "sonovox/result.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

struct PhantomDesc {
  double voxel_mm = 2.0;
  // Optional padding of air around the body's bounding box, in voxels.
  int padding_voxels = 2;
};

// The label of the phantom at a world point (mm). Pure and thread-safe. make_phantom samples it at voxel
// centres, except that above ~2.3 mm voxels the skin shell is thickened to 1.05 voxel so that it stays at
// least one voxel thick (the set of non-air voxels is the same; only the outer band's labels differ).
uint8_t phantom_label_at(const glm::dvec3& p_mm);

// World-space bounding box (mm) that contains every non-air point of the phantom.
void phantom_bounds_mm(glm::dvec3& min_mm, glm::dvec3& max_mm);

// voxel_mm must be in [0.25, 64] and padding_voxels in [0, 1024]; else InvalidArgument.
Result<LabelVolume> make_phantom(const PhantomDesc& desc = {}, const ProgressFn& progress = {});

}  // namespace sonovox
