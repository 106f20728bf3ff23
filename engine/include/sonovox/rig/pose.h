#pragma once
// Poses: per-joint rotations on top of the rest pose, and an optional root transform.
//
// JSON (assets/poses/*.json):
//   { "name": "arms_raised",
//     "joints": { "upper_arm.L": { "euler_deg": [-90, 0, 0] },          // XYZ, R = Rz * Ry * Rx
//                 "upper_arm.R": { "quat_wxyz": [0.707, 0.707, 0, 0] } },
//     "root": { "translation_mm": [0, 0, 0], "euler_deg": [0, 0, 0] } }
// Unknown joint names, NaN/Inf, malformed quaternions (not unit within 1e-3 after parsing) and rotations
// outside a joint's limits are errors that name the joint (and the JSON path).
#include <map>
#include <string>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>

#include "sonovox/result.h"
#include "sonovox/rig/skeleton.h"

namespace sonovox {

struct Pose {
  std::string name = "rest";
  std::map<std::string, glm::dquat> rotations;  // joint name -> local rotation, applied after rest_rotation
  glm::dmat4 root{1.0};                         // world transform applied to the whole posed body (mm)
};

Result<Pose> parse_pose_json(const std::string& text, const std::string& origin = "pose");
Result<Pose> load_pose(const std::string& path);
std::string pose_to_json(const Pose& pose);  // euler_deg form

// Every joint named exists and every rotation lies within the joint's limits.
Status check_pose(const Skeleton& skeleton, const Pose& pose);

// XYZ Euler degrees (R = Rz * Ry * Rx) <-> quaternion.
glm::dquat quat_from_euler_deg(const glm::dvec3& euler_deg);
glm::dvec3 euler_deg_from_quat(const glm::dquat& q);

}  // namespace sonovox
