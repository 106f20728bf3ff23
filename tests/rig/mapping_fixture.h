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

// Puts the fixture's body in a shipped pose, without breathing.
inline void set_named_pose(PhantomRig& fx, const char* name) {
  auto pose = load_pose_spec(name);
  REQUIRE(pose);
  REQUIRE(fx.posed->set_pose(*pose, {.model = BreathModel::None}));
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

// Posed images of the blended body voxels whose posed image no blending bone's rigid inverse sends into
// its own or a relative's rest voxels (the stretched outer side of a strongly bent joint): an inversion
// that starts only from such inverses finds nothing there.
inline std::vector<glm::dvec3> stretched_side_points(const OwnershipField& field, const RestMapper& mapper) {
  const Deformation& def = mapper.deformation();
  const Skeleton& s = field.skeleton();
  const LabelVolume& owners = field.owners();
  const IndexBox box = owners.active_bbox();
  std::vector<glm::dvec3> out;
  for (int k = box.min.z; k <= box.max.z; ++k)
    for (int j = box.min.y; j <= box.max.y; ++j)
      for (int i = box.min.x; i <= box.max.x; ++i) {
        if (owners.label_at({i, j, k}) == kNoOwner) continue;
        const glm::dvec3 q = owners.index_to_world(glm::dvec3(i, j, k));
        const JointWeights w = field.weights_at(q);
        if (w.count < 2) continue;
        const glm::dvec3 p = mapper.forward(q);
        bool started = false;
        for (int n = 0; n < w.count && !started; ++n) {
          const int b = w.joints[size_t(n)];
          const int o = field.owner_at_world(glm::dvec3(glm::inverse(def.skinning[size_t(b)]) * glm::dvec4(p, 1.0)));
          started = o >= 0 && (o == b || s.joints[size_t(o)].parent == b || s.joints[size_t(b)].parent == o);
        }
        if (!started) out.push_back(p);
      }
  return out;
}

}  // namespace sonovox::test
