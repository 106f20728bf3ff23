#pragma once
// Skeleton and Rig: the joint hierarchy of a posable body, in the body's world frame (mm, +x anterior,
// +y left, +z up). glTF files are in metres with +Y up and +Z forward; engine/rig/gltf_io converts
// (body = 1000 * (gltf.z, gltf.x, gltf.y)), so everything here is in body mm.
//
// A joint's rest local transform is T(rest_translation) * R(rest_rotation) * S(rest_scale) relative to its
// parent. The shipped rigs keep rest_rotation = identity, so a pose's Euler angles turn about the body's
// own axes at rest: x (anterior) = abduction/adduction, y (left) = flexion/extension, z (up) = twist.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_precision.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "sonovox/mesh/surface_mesh.h"
#include "sonovox/result.h"

namespace sonovox {

inline constexpr int kMaxJoints = 64;  // GPU tables and owner ids (uint8) assume at most this many

// Allowed pose rotation of a joint as XYZ Euler degrees (R = Rz * Ry * Rx) about its rest frame's axes.
struct JointLimits {
  bool enabled = false;
  glm::dvec3 min_deg{-180.0};
  glm::dvec3 max_deg{180.0};
};

struct Joint {
  std::string name;
  int parent = -1;                     // index into Skeleton::joints, < own index; -1 for the root
  glm::dvec3 rest_translation{0.0};    // mm, in the parent's frame
  glm::dquat rest_rotation{1, 0, 0, 0};
  glm::dvec3 rest_scale{1.0};
  glm::dmat4 inverse_bind{1.0};        // rest world -> joint local (inverse of rest_world())
  JointLimits limits;
  // Radius (mm) of the joint's blend zone for automatic weights and of the seed's bone collider spheres;
  // 0 = derive from the bone length.
  double radius_mm = 0.0;
};

struct Skeleton {
  std::vector<Joint> joints;  // topologically sorted: parents before children; joints[0] is the root

  int find(std::string_view name) const;             // -1 when absent
  std::vector<int> children(int joint) const;
  std::vector<glm::dmat4> rest_world() const;        // rest joint -> world, per joint
  glm::dvec3 rest_position_mm(int joint) const;      // rest world position of the joint's origin
  // Checks: 1..kMaxJoints joints, unique non-empty names, parent < index, exactly one root (index 0),
  // finite transforms, inverse_bind consistent with the rest transforms (within 1e-3 mm), limits ordered.
  Status validate() const;
};

// Per-vertex skin influences in glTF's JOINTS_0 / WEIGHTS_0 form: up to four joints, weights sum to 1.
struct SkinInfluences {
  std::vector<glm::u16vec4> joints;
  std::vector<glm::vec4> weights;
  size_t size() const { return joints.size(); }
};

struct SkinnedMesh {
  SurfaceMesh mesh;           // rest pose, body mm
  SkinInfluences influences;  // one per mesh vertex
};

// The rig's breathing description (glTF extras "sonovox_breathing"; defaults fit an adult).
struct BreathingDesc {
  std::string chest_joint = "chest";  // the bone the seed's method scales
  double period_s = 4.0;              // the simulator's default cycle
  double chest_scale = 0.04;          // seed's method: chest bone scale 1 + chest_scale at full breath
  double organ_shift_mm = 15.0;       // diaphragm, liver, kidneys, spleen move this far caudally (-z)
  double chest_expansion_mm = 8.0;    // chest wall moves out (anterior and lateral) this far
  double diaphragm_z_mm = 0.0;        // rest height of the diaphragm's dome top; 0 = derive from joints
  double pelvis_z_mm = 0.0;           // below this nothing moves; 0 = derive from joints
  double top_z_mm = 0.0;              // above this (base of the neck) nothing moves; 0 = derive from joints
  // The trunk's cross-section the field lives in: an ellipse centred at (center_x, center_y) with half
  // axes half_depth (x) and half_width (y); 0 = derive from the shoulder and hip joints.
  double trunk_center_x_mm = 0.0;
  double trunk_center_y_mm = 0.0;
  double trunk_half_depth_mm = 0.0;
  double trunk_half_width_mm = 0.0;
};

struct Rig {
  std::string name;
  std::string source;                  // file it came from, or "generated: …"
  Skeleton skeleton;
  std::optional<SkinnedMesh> skin;     // present when the glTF had a skinned mesh
  BreathingDesc breathing;
};

// The humanoid joint set the shipped rigs share (names, hierarchy, limits, blend radii), parents first:
// pelvis (root), spine_lower, spine_upper, chest, neck, head, head_end, and per side (.L = +y, .R = -y)
// clavicle, upper_arm (shoulder), forearm (elbow), hand (wrist), hand_end (finger tips), thigh (hip),
// shin (knee), foot (ankle), foot_end (toe tips). The *_end joints are tails that only give the last
// bone of a chain its length; poses leave them alone (limits 0).
std::vector<std::string> humanoid_joint_names();
// A rig of that joint set with identity rest rotations and the given rest world positions (mm; every
// name of humanoid_joint_names() must be present).
Result<Rig> make_humanoid_rig(const std::vector<std::pair<std::string, glm::dvec3>>& positions_mm,
                              const std::string& name, const std::string& source);
// The built-in phantom's rig, from the phantom's own joint centres (sonovox/volume/phantom_rig.h).
Result<Rig> make_phantom_rig();

}  // namespace sonovox
