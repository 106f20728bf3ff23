#pragma once
// Shared by the mapping tests: the phantom at a test resolution, its rig and ownership field, and the
// body samples of a pose (forward images of rest voxel centres).
#include <random>
#include <vector>

#include <catch2/catch_test_macros.hpp>

#include "sonovox/rig/mapping.h"
#include "sonovox/rig/posed_body.h"
#include "sonovox/volume/phantom.h"

namespace sonovox::test {

inline constexpr double kMapTestVoxelMm = 3.0;

struct PhantomRig {
  LabelVolume body;
  std::optional<PosedBody> posed;
};

// One per test process (building the field takes a moment).
inline PhantomRig& phantom_rig() {
  static PhantomRig* rig = [] {
    auto* r = new PhantomRig();
    auto body = make_phantom({.voxel_mm = kMapTestVoxelMm});
    if (!body) FAIL("make_phantom: " << body.error().message);
    r->body = std::move(*body);
    auto spec = load_rig_spec("phantom");
    if (!spec) FAIL("load_rig_spec(phantom): " << spec.error().message);
    auto posed = PosedBody::create(r->body, std::move(*spec));
    if (!posed) FAIL("PosedBody::create: " << posed.error().message);
    r->posed.emplace(std::move(*posed));
    return r;
  }();
  return *rig;
}

// `count` random rest points in body voxels (voxel centres jittered within the voxel), seeded.
inline std::vector<glm::dvec3> body_rest_samples(const OwnershipField& field, size_t count, uint32_t seed) {
  const LabelVolume& owners = field.owners();
  const IndexBox box = owners.active_bbox();
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> dx(box.min.x, box.max.x), dy(box.min.y, box.max.y), dz(box.min.z, box.max.z);
  std::uniform_real_distribution<double> jitter(-0.45, 0.45);
  std::vector<glm::dvec3> out;
  while (out.size() < count) {
    const glm::ivec3 ijk(dx(rng), dy(rng), dz(rng));
    if (owners.label_at(ijk) == kNoOwner) continue;
    out.push_back(owners.index_to_world(glm::dvec3(ijk) + glm::dvec3(jitter(rng), jitter(rng), jitter(rng))));
  }
  return out;
}

}  // namespace sonovox::test
