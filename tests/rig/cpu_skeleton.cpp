// Skeleton queries and validation; the phantom's generated rig.
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include "rig_core_test_util.h"
#include "sonovox/volume/phantom.h"
#include "sonovox/volume/phantom_rig.h"

using namespace sonovox;
using Catch::Matchers::ContainsSubstring;

TEST_CASE("skeleton: find, children, rest world transforms", "[rig][skeleton]") {
  const Rig rig = test::tiny_rig(false);
  const Skeleton& sk = rig.skeleton;
  REQUIRE(sk.find("leg") == 3);
  REQUIRE(sk.find("nope") == -1);
  REQUIRE(sk.children(0) == std::vector<int>{1, 3});
  REQUIRE(sk.children(2).empty());
  REQUIRE(glm::length(sk.rest_position_mm(2) - glm::dvec3(5, 0, 1300)) < 1e-12);
  REQUIRE(glm::length(sk.rest_position_mm(4) - glm::dvec3(0, 80, 500)) < 1e-12);
  REQUIRE(sk.validate().ok());
  // A rotated, scaled parent carries its children.
  Skeleton s2 = sk;
  s2.joints[0].rest_rotation = glm::angleAxis(glm::radians(90.0), glm::dvec3(0, 0, 1));
  s2.joints[0].rest_scale = glm::dvec3(2.0);
  // leg's translation (0, 80, -100) -> scaled x2, turned 90 about z: (-160, 0, -200) from (0, 0, 1000).
  REQUIRE(glm::length(s2.rest_position_mm(3) - glm::dvec3(-160, 0, 800)) < 1e-9);
}

TEST_CASE("skeleton: validate names what is wrong", "[rig][skeleton]") {
  auto err = [](const Skeleton& s) {
    auto st = s.validate();
    REQUIRE_FALSE(st.ok());
    return st.error().message;
  };
  const Skeleton good = test::tiny_rig(false).skeleton;
  Skeleton s = good;
  s.joints[3].parent = -1;
  REQUIRE_THAT(err(s), ContainsSubstring("joint 3 'leg' is a second skeleton root"));
  s = good;
  s.joints[1].parent = 2;
  REQUIRE_THAT(err(s), ContainsSubstring("joint 1 'spine' has parent 2, which does not come before it"));
  s = good;
  s.joints[4].name = "leg";
  REQUIRE_THAT(err(s), ContainsSubstring("joint 4: name 'leg' is used by another joint"));
  s = good;
  s.joints[2].inverse_bind[3][0] += 0.01;
  REQUIRE_THAT(err(s), ContainsSubstring("joint 2 'head': inverse bind matrix does not invert"));
  s = good;
  s.joints[2].inverse_bind[1][1] = std::nan("");
  REQUIRE_THAT(err(s), ContainsSubstring("joint 2 'head' has a non-finite"));
  s = good;
  s.joints[1].limits.min_deg.y = 80;
  REQUIRE_THAT(err(s), ContainsSubstring("joint 1 'spine': limit on axis y is [80, 60]"));
  s = good;
  s.joints.clear();
  REQUIRE_THAT(err(s), ContainsSubstring("no joints"));
  s = good;
  while (s.joints.size() <= size_t(kMaxJoints)) {
    Joint j = s.joints.back();
    j.name += "x";
    j.parent = int(s.joints.size()) - 1;
    j.rest_translation = glm::dvec3(0);
    s.joints.push_back(j);
  }
  REQUIRE_THAT(err(s), ContainsSubstring("at most 64"));
}

TEST_CASE("skeleton: the phantom rig has its joints at the phantom's joints", "[rig][skeleton]") {
  auto rig = make_phantom_rig();
  REQUIRE(rig.ok());
  const Skeleton& sk = rig->skeleton;
  REQUIRE(sk.joints.size() >= 20);
  REQUIRE(sk.validate().ok());
  REQUIRE(humanoid_joint_names().size() == sk.joints.size());
  for (const PhantomJoint& pj : phantom_joints()) {
    const int j = sk.find(pj.name);
    INFO(pj.name);
    REQUIRE(j >= 0);
    REQUIRE(glm::length(sk.rest_position_mm(j) - pj.position_mm) < 1e-9);
    REQUIRE(sk.joints[size_t(j)].rest_rotation == glm::dquat(1, 0, 0, 0));
    REQUIRE(sk.joints[size_t(j)].radius_mm > 0);
  }
  // ".L" is the body's left (+y), and the limbs hang below their roots.
  REQUIRE(sk.rest_position_mm(sk.find("hand.L")).y > 200);
  REQUIRE(sk.rest_position_mm(sk.find("hand.R")).y < -200);
  REQUIRE(sk.rest_position_mm(sk.find("foot.L")).z < sk.rest_position_mm(sk.find("shin.L")).z);
  REQUIRE(sk.rest_position_mm(sk.find("shin.L")).z < sk.rest_position_mm(sk.find("thigh.L")).z);
  // Every joint except the tails lies inside the phantom's body; the limb joints sit in or next to bone.
  for (size_t i = 0; i < sk.joints.size(); ++i) {
    const std::string& n = sk.joints[i].name;
    if (n.find("_end") != std::string::npos) continue;
    INFO(n);
    REQUIRE(phantom_label_at(sk.rest_position_mm(int(i))) != 0);
  }
  for (const char* n : {"upper_arm.L", "thigh.R", "shin.L", "forearm.R"}) {
    const glm::dvec3 p = sk.rest_position_mm(sk.find(n));
    bool bone = false;
    for (double dz = -20; dz <= 20 && !bone; dz += 2) {
      const uint8_t l = phantom_label_at(p + glm::dvec3(0, 0, dz));
      bone = l == 84 || l == 92;
    }
    INFO(n);
    REQUIRE(bone);
  }
}
