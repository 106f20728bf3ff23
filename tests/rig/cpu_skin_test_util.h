#pragma once
// Helpers of the skinning/weights tests (cpu_weights*.cpp, cpu_skin*.cpp, gpu_skin*.cpp): small skeletons
// built in code and deformations posed by hand (independent of the pose/glTF code).
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/rig/deformation.h"
#include "sonovox/rig/skeleton.h"
#include "sonovox/rig/weights.h"
#include "sonovox/volume/phantom.h"

namespace sonovox::test {

// The phantom's rig and its 4 mm marching-cubes skin with automatic weights, built once per process.
struct PhantomSkin {
  Rig rig;
  SkinnedMesh skin;
};
inline const PhantomSkin& phantom_skin() {
  static const PhantomSkin ps = [] {
    auto body = make_phantom({.voxel_mm = 4.0});
    SVX_CHECK(body.ok(), "phantom");
    auto rig = make_phantom_rig();
    SVX_CHECK(rig.ok(), "rig");
    auto field = OwnershipField::build(*body, rig->skeleton);
    SVX_CHECK(field.ok(), "field");
    auto meshes = marching_cubes_cpu(*body, {});
    SVX_CHECK(meshes.ok() && !meshes->layers.empty(), "mesh");
    PhantomSkin out{std::move(rig).value(), {}};
    out.skin.mesh = meshes->layers[0];
    auto inf = skin_weights(out.skin.mesh, *field);
    SVX_CHECK(inf.ok(), inf.ok() ? "" : inf.error().message);
    out.skin.influences = std::move(inf).value();
    return out;
  }();
  return ps;
}

struct JointSpecW {
  std::string name;
  int parent;
  glm::dvec3 head_mm;
};

// Joints at the given world heads, identity rest rotations.
inline Skeleton make_skeleton(const std::vector<JointSpecW>& specs) {
  Skeleton sk;
  for (const JointSpecW& s : specs) {
    Joint j;
    j.name = s.name;
    j.parent = s.parent;
    j.rest_translation = s.parent >= 0 ? s.head_mm - specs[size_t(s.parent)].head_mm : s.head_mm;
    j.inverse_bind = glm::translate(glm::dmat4(1.0), -s.head_mm);
    sk.joints.push_back(j);
  }
  return sk;
}

// Posed world of each joint = parent posed * T(rest_translation) * R(local); skinning = posed * inverse_bind.
inline Deformation pose_by_hand(const Skeleton& sk, const std::map<int, glm::dquat>& local,
                                const glm::dmat4& root = glm::dmat4(1.0)) {
  Deformation d;
  std::vector<glm::dmat4> world(sk.joints.size());
  for (size_t i = 0; i < sk.joints.size(); ++i) {
    const Joint& j = sk.joints[i];
    glm::dmat4 m = glm::translate(glm::dmat4(1.0), j.rest_translation);
    if (auto it = local.find(int(i)); it != local.end()) m = m * glm::mat4_cast(it->second);
    world[i] = (j.parent >= 0 ? world[size_t(j.parent)] : root) * m;
    d.skinning.push_back(world[i] * j.inverse_bind);
  }
  return d;
}

inline glm::dquat axis_angle_deg(double deg, const glm::dvec3& axis) {
  return glm::angleAxis(glm::radians(deg), glm::normalize(axis));
}

}  // namespace sonovox::test
