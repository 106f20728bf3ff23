// Poses: JSON parsing and its errors, Euler <-> quaternion, joint limits, forward kinematics.
#include <cmath>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include "rig_core_test_util.h"
#include "sonovox/rig/deformation.h"
#include "sonovox/rig/pose.h"

using namespace sonovox;
using Catch::Matchers::ContainsSubstring;

namespace {
bool close(const glm::dvec3& a, const glm::dvec3& b, double tol) { return glm::length(a - b) <= tol; }
}  // namespace

TEST_CASE("pose: Euler XYZ degrees (R = Rz Ry Rx) and quaternions convert both ways", "[rig][pose]") {
  // Rx(90) takes +y to +z; Rz(90) takes +x to +y; the order: x first, then y, then z.
  REQUIRE(close(quat_from_euler_deg({90, 0, 0}) * glm::dvec3(0, 1, 0), {0, 0, 1}, 1e-12));
  REQUIRE(close(quat_from_euler_deg({0, 0, 90}) * glm::dvec3(1, 0, 0), {0, 1, 0}, 1e-12));
  const glm::dquat q = quat_from_euler_deg({90, 0, 90});
  REQUIRE(close(q * glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1), 1e-12));  // z about z stays z
  REQUIRE(close(q * glm::dvec3(0, 0, 1), glm::dvec3(1, 0, 0), 1e-12));  // x: +z -> -y; z: -y -> +x
  for (const glm::dvec3 e : {glm::dvec3(10, 20, 30), glm::dvec3(-170, 45, 120), glm::dvec3(0, -89, 5), glm::dvec3(33, 0, -150)}) {
    INFO(e.x << " " << e.y << " " << e.z);
    REQUIRE(close(euler_deg_from_quat(quat_from_euler_deg(e)), e, 1e-9));
  }
  // At y = -90 only x + z is defined; the quaternion still comes back.
  const glm::dquat g = quat_from_euler_deg({20, -90, 10});
  REQUIRE(std::abs(glm::dot(quat_from_euler_deg(euler_deg_from_quat(g)), g)) > 1 - 1e-12);
}

TEST_CASE("pose: JSON with Euler angles, quaternions and a root transform", "[rig][pose]") {
  auto p = parse_pose_json(R"({"name": "t", "joints": {"spine": {"euler_deg": [0, 30, 0]},
                                 "leg": {"quat_wxyz": [0.7071068, 0.7071068, 0, 0]}},
                               "root": {"translation_mm": [10, 20, 30], "euler_deg": [0, 0, 90]}})");
  REQUIRE(p.ok());
  REQUIRE(p->name == "t");
  REQUIRE(p->rotations.size() == 2);
  REQUIRE(close(euler_deg_from_quat(p->rotations.at("spine")), {0, 30, 0}, 1e-9));
  REQUIRE(close(euler_deg_from_quat(p->rotations.at("leg")), {90, 0, 0}, 1e-4));
  REQUIRE(close(glm::dvec3(p->root * glm::dvec4(1, 0, 0, 1)), {10, 21, 30}, 1e-12));
  // pose_to_json gives the same pose back.
  auto again = parse_pose_json(pose_to_json(*p));
  REQUIRE(again.ok());
  for (const auto& [name, q] : p->rotations) REQUIRE(std::abs(glm::dot(again->rotations.at(name), q)) > 1 - 1e-12);
  for (int c = 0; c < 4; ++c) REQUIRE(close(glm::dvec3(again->root[c]), glm::dvec3(p->root[c]), 1e-9));
}

TEST_CASE("pose: malformed JSON is refused with the joint and the JSON path", "[rig][pose]") {
  auto err = [](const std::string& text) {
    auto p = parse_pose_json(text, "p.json");
    REQUIRE_FALSE(p.ok());
    return p.error().message;
  };
  REQUIRE_THAT(err("{"), ContainsSubstring("p.json: not valid JSON"));
  REQUIRE_THAT(err(R"({"joints": {"leg": {"euler_deg": [1, 2]}}})"),
               ContainsSubstring("joint 'leg' (joints.leg).euler_deg: expected an array of 3 numbers"));
  REQUIRE_THAT(err(R"({"joints": {"leg": {"euler_deg": [1, "x", 3]}}})"), ContainsSubstring("joints.leg).euler_deg[1]"));
  REQUIRE_THAT(err(R"({"joints": {"leg": {"quat_wxyz": [1, 1, 0, 0]}}})"), ContainsSubstring("not a unit quaternion"));
  REQUIRE_THAT(err(R"({"joints": {"leg": {"euler_deg": [0, 0, 0], "quat_wxyz": [1, 0, 0, 0]}}})"), ContainsSubstring("not both"));
  REQUIRE_THAT(err(R"({"joints": {"leg": {"eulr_deg": [0, 0, 0]}}})"), ContainsSubstring("unknown key 'eulr_deg'"));
  REQUIRE_THAT(err(R"({"joint": {}})"), ContainsSubstring("unknown key 'joint'"));
  REQUIRE_THAT(err(R"({"root": {"translation_mm": [0, 0]}})"), ContainsSubstring("root.translation_mm"));
  // Numbers too large for a double (infinite) are not accepted either.
  REQUIRE_FALSE(parse_pose_json(R"({"joints": {"leg": {"euler_deg": [1e999, 0, 0]}}})").ok());
}

TEST_CASE("pose: check_pose names unknown joints, NaN and rotations outside the limits", "[rig][pose]") {
  const Rig rig = test::tiny_rig(false);
  Pose pose;
  pose.name = "p";
  pose.rotations["spine"] = quat_from_euler_deg({0, 50, 0});  // spine: y in [-30, 60]
  REQUIRE(check_pose(rig.skeleton, pose).ok());
  pose.rotations["spine"] = quat_from_euler_deg({0, 70, 0});
  auto st = check_pose(rig.skeleton, pose);
  REQUIRE_FALSE(st.ok());
  REQUIRE_THAT(st.error().message, ContainsSubstring("pose 'p': joint 'spine' (joints.spine): rotation (euler_deg [0, 70, 0]) is outside"));
  pose.rotations["spine"] = glm::dquat(std::nan(""), 0, 0, 0);
  REQUIRE_THAT(check_pose(rig.skeleton, pose).error().message, ContainsSubstring("joint 'spine' (joints.spine): rotation is not finite"));
  pose.rotations.clear();
  pose.rotations["tail"] = glm::dquat(1, 0, 0, 0);
  REQUIRE_THAT(check_pose(rig.skeleton, pose).error().message, ContainsSubstring("joint 'tail' (joints.tail) is not a joint of the rig"));
  // evaluate_deformation refuses the same pose rather than tearing the mesh.
  REQUIRE_FALSE(evaluate_deformation(rig, pose).ok());
  // Gimbal lock (y = -90): leg allows x in [-30, 60], z in [-45, 45], y in [-120, 30].
  pose.rotations.clear();
  pose.rotations["leg"] = quat_from_euler_deg({0, -90, 0});
  REQUIRE(check_pose(rig.skeleton, pose).ok());
  pose.rotations["leg"] = quat_from_euler_deg({60, -90, 40});  // x + z = 100 <= 105
  REQUIRE(check_pose(rig.skeleton, pose).ok());
  pose.rotations["leg"] = quat_from_euler_deg({60, -90, 50});  // x + z = 110 > 105
  REQUIRE_FALSE(check_pose(rig.skeleton, pose).ok());
  // The other Euler form of the same rotation is accepted: (x + 180, 180 - y, z + 180).
  pose.rotations["spine"] = quat_from_euler_deg({180, 150, 180});  // = (0, 30, 0)
  pose.rotations.erase("leg");
  REQUIRE(check_pose(rig.skeleton, pose).ok());
}

TEST_CASE("pose: forward kinematics moves a child joint where the rotation says", "[rig][pose]") {
  const Rig rig = test::tiny_rig(false);
  const auto rest = rig.skeleton.rest_world();
  Pose pose;
  // leg hangs from (0, 80, 900) to the foot (0, 80, 500); rotating the leg joint -60 about y (hip
  // flexion) swings the foot forwards (+x) and up.
  pose.rotations["leg"] = quat_from_euler_deg({0, -60, 0});
  auto d = evaluate_deformation(rig, pose, {0.0, BreathModel::None});
  REQUIRE(d.ok());
  const glm::dvec3 foot_rest(rest[4][3]);
  const glm::dvec3 foot = glm::dvec3(d->skinning[4] * glm::dvec4(foot_rest, 1));
  const double a = glm::radians(60.0);
  REQUIRE(close(foot, glm::dvec3(0, 80, 900) + glm::dvec3(400 * std::sin(a), 0, -400 * std::cos(a)), 1e-9));
  // The leg joint itself stays; the spine and head do not move at all.
  REQUIRE(close(glm::dvec3(d->skinning[3] * glm::dvec4(0, 80, 900, 1)), {0, 80, 900}, 1e-9));
  for (int j : {0, 1, 2}) {
    for (int c = 0; c < 4; ++c) REQUIRE(close(glm::dvec3(d->skinning[size_t(j)][c]), glm::dvec3(glm::dmat4(1.0)[c]), 1e-12));
  }
  // A root transform moves everything.
  pose.root = glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0, 50));
  d = evaluate_deformation(rig, pose, {0.0, BreathModel::None});
  REQUIRE(close(glm::dvec3(d->skinning[2] * glm::dvec4(5, 0, 1300, 1)), {5, 0, 1350}, 1e-9));
  // NaN phase is an error; phases wrap.
  REQUIRE_FALSE(evaluate_deformation(rig, pose, {std::nan(""), BreathModel::OrganMotion}).ok());
  REQUIRE(std::abs(BreathState{1.5}.amount() - 1.0) < 1e-12);
}
