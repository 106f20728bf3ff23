// The shipped rigs (assets/rigs) and poses (assets/poses): they load, validate, regenerate, and every
// pose fits both rigs' limits. The AustinMan rig's joints lie in AustinMan's bones and body.
#include <filesystem>

#include <catch2/catch_test_macros.hpp>

#include "sonovox/rig/deformation.h"
#include "sonovox/rig/gltf_io.h"
#include "sonovox/rig/pose.h"
#include "sonovox/volume/body.h"
#include "test_support.h"

using namespace sonovox;

namespace {

const char* kPoses[] = {"rest", "arms_raised_90", "arm_forward", "knee_bent_60", "sitting", "torso_twist_30"};

std::string asset(const std::string& rel) { return std::string(SONOVOX_ASSETS_DIR) + "/" + rel; }

Rig load(const char* name) {
  auto r = load_rig(asset(std::string("rigs/") + name));
  INFO(name << ": " << (r.ok() ? "" : r.error().message));
  REQUIRE(r.ok());
  REQUIRE(r->skeleton.validate().ok());
  return std::move(r).value();
}

}  // namespace

TEST_CASE("assets: the shipped phantom rig is what make-phantom generates", "[rig][assets]") {
  const Rig shipped = load("phantom.gltf");
  auto made = make_phantom_rig();
  REQUIRE(made.ok());
  REQUIRE(shipped.skeleton.joints.size() == made->skeleton.joints.size());
  // Compared by name: the loader's topological order of siblings is not guaranteed to be the generator's.
  for (size_t i = 0; i < shipped.skeleton.joints.size(); ++i) {
    const Joint& a = shipped.skeleton.joints[i];
    INFO(a.name);
    const int k = made->skeleton.find(a.name);
    REQUIRE(k >= 0);
    const Joint& b = made->skeleton.joints[size_t(k)];
    const auto parent_name = [](const Skeleton& s, int p) { return p < 0 ? std::string() : s.joints[size_t(p)].name; };
    REQUIRE(parent_name(shipped.skeleton, a.parent) == parent_name(made->skeleton, b.parent));
    REQUIRE(glm::length(shipped.skeleton.rest_position_mm(int(i)) - made->skeleton.rest_position_mm(k)) < 1e-6);
    REQUIRE(glm::length(a.limits.min_deg - b.limits.min_deg) < 1e-9);
    REQUIRE(glm::length(a.limits.max_deg - b.limits.max_deg) < 1e-9);
    REQUIRE(a.radius_mm == b.radius_mm);
  }
}

TEST_CASE("assets: both rigs share the joint names, and every shipped pose passes their limits", "[rig][assets]") {
  const Rig rigs[] = {load("phantom.gltf"), load("austinman.gltf")};
  REQUIRE(rigs[0].skeleton.joints.size() >= 20);
  for (const Rig& rig : rigs) {
    INFO(rig.name);
    REQUIRE(rig.skeleton.joints.size() == humanoid_joint_names().size());
    for (const std::string& n : humanoid_joint_names()) REQUIRE(rig.skeleton.find(n) >= 0);
    REQUIRE(make_breath_field(rig, 1.0).ok());
    for (const char* name : kPoses) {
      auto pose = load_pose(asset(std::string("poses/") + name + ".json"));
      INFO(name);
      REQUIRE(pose.ok());
      REQUIRE(pose->name == name);
      auto st = check_pose(rig.skeleton, *pose);
      INFO((st.ok() ? "" : st.error().message));
      REQUIRE(st.ok());
      REQUIRE(evaluate_deformation(rig, *pose, {0.5}).ok());
    }
  }
}

TEST_CASE("assets: the reference poses do what their names say", "[rig][assets]") {
  const Rig rig = load("phantom.gltf");
  const Skeleton& sk = rig.skeleton;
  auto posed = [&](const char* pose_name, const char* joint) {
    auto pose = load_pose(asset(std::string("poses/") + pose_name + ".json"));
    REQUIRE(pose.ok());
    auto d = evaluate_deformation(rig, *pose, {0.0, BreathModel::None});
    REQUIRE(d.ok());
    const int j = sk.find(joint);
    return glm::dvec3(d->skinning[size_t(j)] * glm::dvec4(sk.rest_position_mm(j), 1));
  };
  auto rest = [&](const char* joint) { return sk.rest_position_mm(sk.find(joint)); };
  // Arms raised 90: the elbows are level with the shoulders, out to the sides.
  for (const char* side : {"L", "R"}) {
    const std::string sh = std::string("upper_arm.") + side, el = std::string("forearm.") + side;
    const glm::dvec3 s = rest(sh.c_str()), e = posed("arms_raised_90", el.c_str());
    REQUIRE(std::abs(e.z - s.z) < 0.3 * glm::length(e - s));  // the rest arms hang ~13 deg abducted
    REQUIRE(std::abs(e.y) > std::abs(s.y) + 0.8 * glm::length(e - s));
  }
  // One arm forward: the right elbow in front of the shoulder, the left arm unchanged.
  REQUIRE(posed("arm_forward", "forearm.R").x > rest("upper_arm.R").x + 200);
  REQUIRE(glm::length(posed("arm_forward", "forearm.L") - rest("forearm.L")) < 1e-9);
  // Knee bent 60: the left ankle goes back (-x) and up.
  const glm::dvec3 ankle = posed("knee_bent_60", "foot.L");
  REQUIRE(ankle.x < rest("foot.L").x - 250);
  REQUIRE(ankle.z > rest("foot.L").z + 150);
  // Sitting: knees in front of the hips at hip height, ankles under the knees.
  const glm::dvec3 knee = posed("sitting", "shin.R"), ank = posed("sitting", "foot.R");
  REQUIRE(knee.x > rest("thigh.R").x + 350);
  REQUIRE(std::abs(knee.z - rest("thigh.R").z) < 30);
  REQUIRE(std::abs(ank.x - knee.x) < 40);
  REQUIRE(ank.z < knee.z - 350);
  // Torso twist 30: the shoulders turn about the vertical axis by 30 degrees.
  const glm::dvec3 a = rest("upper_arm.L") - rest("upper_arm.R");
  const glm::dvec3 b = posed("torso_twist_30", "upper_arm.L") - posed("torso_twist_30", "upper_arm.R");
  const double angle = glm::degrees(std::acos(glm::dot(glm::normalize(glm::dvec2(a)), glm::normalize(glm::dvec2(b)))));
  REQUIRE(std::abs(angle - 30.0) < 0.5);
}

TEST_CASE("assets: AustinMan's rig has its joints in AustinMan's body and bones", "[rig][assets][austinman]") {
  SVX_REQUIRE_AUSTINMAN(dir, "2mm");
  const Rig rig = load("austinman.gltf");
  auto body = load_body(dir);
  REQUIRE(body.ok());
  const Skeleton& sk = rig.skeleton;
  auto near_label = [&](const glm::dvec3& p, double radius, auto pred) {
    for (double dz = -radius; dz <= radius; dz += 2)
      for (double dy = -radius; dy <= radius; dy += 2)
        for (double dx = -radius; dx <= radius; dx += 2)
          if (pred(body->label_at_world(p + glm::dvec3(dx, dy, dz)))) return true;
    return false;
  };
  auto is_bone = [](uint8_t l) { return l == 84 || l == 92; };
  for (size_t i = 0; i < sk.joints.size(); ++i) {
    const std::string& n = sk.joints[i].name;
    const glm::dvec3 p = sk.rest_position_mm(int(i));
    INFO(n << " at " << p.x << ", " << p.y << ", " << p.z);
    if (n.find("_end") != std::string::npos) {
      REQUIRE(near_label(p, 12, [](uint8_t l) { return l != 0; }));  // tails: at the surface (finger / toe tips, vertex)
      continue;
    }
    REQUIRE(body->label_at_world(p) != 0);
    // Articulations lie between bone ends: bone within 12 mm (a joint space and cartilage are thinner).
    REQUIRE(near_label(p, 12, is_bone));
  }
  // Left is +y; the head is on top, the feet at the bottom.
  REQUIRE(sk.rest_position_mm(sk.find("hand.L")).y > sk.rest_position_mm(sk.find("hand.R")).y + 200);
  REQUIRE(sk.rest_position_mm(sk.find("head")).z > sk.rest_position_mm(sk.find("neck")).z);
  REQUIRE(sk.rest_position_mm(sk.find("foot.L")).z < sk.rest_position_mm(sk.find("shin.L")).z - 300);
}
