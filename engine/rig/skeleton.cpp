// Skeleton queries and checks; the built-in phantom's rig (joints at the phantom's own joints).
#include "sonovox/rig/skeleton.h"

#include <cmath>
#include <set>

#include "rig_core_math.h"
#include "sonovox/volume/phantom_rig.h"

namespace sonovox {

using rig_core::finite;

int Skeleton::find(std::string_view name) const {
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return int(i);
  }
  return -1;
}

std::vector<int> Skeleton::children(int joint) const {
  std::vector<int> out;
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].parent == joint && int(i) != joint) out.push_back(int(i));
  }
  return out;
}

std::vector<glm::dmat4> Skeleton::rest_world() const {
  std::vector<glm::dmat4> world(joints.size());
  for (size_t i = 0; i < joints.size(); ++i) {
    const Joint& j = joints[i];
    const glm::dmat4 local = rig_core::rest_local(j);
    SVX_CHECK(j.parent < int(i), "joint ", i, " '", j.name, "' has parent ", j.parent, " (not sorted)");
    world[i] = j.parent < 0 ? local : world[size_t(j.parent)] * local;
  }
  return world;
}

glm::dvec3 Skeleton::rest_position_mm(int joint) const {
  SVX_CHECK(joint >= 0 && size_t(joint) < joints.size(), "joint index ", joint, " of ", joints.size());
  return glm::dvec3(rest_world()[size_t(joint)][3]);
}

Status Skeleton::validate() const {
  if (joints.empty()) return fail(ErrorCode::InvalidArgument, "skeleton has no joints");
  if (joints.size() > size_t(kMaxJoints)) {
    return fail(ErrorCode::InvalidArgument, "skeleton has ", joints.size(), " joints; at most ", kMaxJoints,
                " are supported");
  }
  std::set<std::string> names;
  for (size_t i = 0; i < joints.size(); ++i) {
    const Joint& j = joints[i];
    if (j.name.empty()) return fail(ErrorCode::InvalidArgument, "joint ", i, " has no name");
    if (!names.insert(j.name).second) {
      return fail(ErrorCode::InvalidArgument, "joint ", i, ": name '", j.name, "' is used by another joint");
    }
    if (i == 0 && j.parent != -1) {
      return fail(ErrorCode::InvalidArgument, "joint 0 '", j.name, "' must be the root (parent -1), has parent ",
                  j.parent);
    }
    if (i > 0 && j.parent < 0) {
      return fail(ErrorCode::InvalidArgument, "joint ", i, " '", j.name,
                  "' is a second skeleton root (only joint 0 may have no parent)");
    }
    if (i > 0 && j.parent >= int(i)) {
      return fail(ErrorCode::InvalidArgument, "joint ", i, " '", j.name, "' has parent ", j.parent,
                  ", which does not come before it (parents must precede children)");
    }
    if (!finite(j.rest_translation) || !finite(j.rest_rotation) || !finite(j.rest_scale) || !finite(j.inverse_bind)) {
      return fail(ErrorCode::InvalidArgument, "joint ", i, " '", j.name, "' has a non-finite rest transform or inverse bind matrix");
    }
    if (std::abs(glm::length(j.rest_rotation) - 1.0) > 1e-3) {
      return fail(ErrorCode::InvalidArgument, "joint ", i, " '", j.name, "': rest rotation is not a unit quaternion (length ",
                  glm::length(j.rest_rotation), ")");
    }
    if (!(j.rest_scale.x > 0 && j.rest_scale.y > 0 && j.rest_scale.z > 0)) {
      return fail(ErrorCode::InvalidArgument, "joint ", i, " '", j.name, "': rest scale must be positive");
    }
    if (!(j.radius_mm >= 0) || !std::isfinite(j.radius_mm)) {
      return fail(ErrorCode::InvalidArgument, "joint ", i, " '", j.name, "': radius_mm ", j.radius_mm, " must be >= 0");
    }
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(j.limits.min_deg[a]) || !std::isfinite(j.limits.max_deg[a]) ||
          j.limits.min_deg[a] > j.limits.max_deg[a]) {
        return fail(ErrorCode::InvalidArgument, "joint ", i, " '", j.name, "': limit on axis ", "xyz"[a], " is [",
                    j.limits.min_deg[a], ", ", j.limits.max_deg[a], "] (min must not exceed max)");
      }
    }
  }
  const std::vector<glm::dmat4> world = rest_world();
  for (size_t i = 0; i < joints.size(); ++i) {
    // inverse_bind * rest_world must be the identity: points within 1 m of the joint land within 1e-3 mm.
    const glm::dmat4 e = joints[i].inverse_bind * world[i];
    double err = 0;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) err = std::max(err, std::abs(e[c][r] - (c == r ? 1.0 : 0.0)) * 1000.0);
    for (int r = 0; r < 3; ++r) err = std::max(err, std::abs(e[3][r]));
    if (!(err <= 1e-3)) {
      return fail(ErrorCode::InvalidArgument, "joint ", i, " '", joints[i].name,
                  "': inverse bind matrix does not invert the rest transform (off by ", err, " mm)");
    }
  }
  return ok_status();
}

namespace {

struct JointSpec {
  std::string name;
  std::string parent;
  glm::dvec3 min_deg, max_deg;
  double radius_mm;
};

// Limits about the body axes at rest (x anterior: abduction, y left: flexion/extension, z up: twist).
// Left limbs abduct with +x, right ones with -x; the tables mirror them.
std::vector<JointSpec> humanoid_specs() {
  using glm::dvec3;
  std::vector<JointSpec> s = {
      {"pelvis", "", dvec3(-180), dvec3(180), 110},
      {"spine_lower", "pelvis", {-25, -30, -30}, {25, 60, 30}, 90},
      {"spine_upper", "spine_lower", {-25, -30, -40}, {25, 60, 40}, 90},
      {"chest", "spine_upper", {-20, -20, -30}, {20, 40, 30}, 100},
      {"neck", "chest", {-35, -45, -60}, {35, 60, 60}, 45},
      {"head", "neck", {-35, -40, -80}, {35, 45, 80}, 60},
      {"head_end", "head", dvec3(0), dvec3(0), 20},
  };
  // Parents first, in depth-first order (the order a glTF's node tree gives back): arms, then legs.
  for (int part = 0; part < 2; ++part) {
    for (int side = 0; side < 2; ++side) {
      const bool left = side == 0;
      const std::string sfx = left ? ".L" : ".R";
      auto mirror_x = [&](dvec3 lo, dvec3 hi) {  // limits given for the left side; x and z flip on the right
        if (left) return std::pair{lo, hi};
        return std::pair{dvec3(0.0 - hi.x, lo.y, 0.0 - hi.z), dvec3(0.0 - lo.x, hi.y, 0.0 - lo.z)};
      };
      auto add = [&](const std::string& name, const std::string& parent, dvec3 lo, dvec3 hi, double r) {
        const bool central = parent == "chest" || parent == "pelvis";
        auto [a, b] = mirror_x(lo, hi);
        s.push_back({name + sfx, central ? parent : parent + sfx, a, b, r});
      };
      if (part == 0) {
        add("clavicle", "chest", {-15, -20, -30}, {30, 20, 30}, 35);
        add("upper_arm", "clavicle", {-45, -180, -90}, {180, 60, 90}, 50);
        add("forearm", "upper_arm", {-5, -150, -90}, {5, 0, 90}, 38);
        add("hand", "forearm", {-30, -80, -20}, {30, 80, 20}, 28);
        add("hand_end", "hand", dvec3(0), dvec3(0), 15);
      } else {
        add("thigh", "pelvis", {-30, -130, -45}, {60, 30, 45}, 75);
        add("shin", "thigh", {-5, 0, -30}, {5, 150, 30}, 50);
        add("foot", "shin", {-25, -30, -25}, {25, 50, 25}, 38);
        add("foot_end", "foot", dvec3(0), dvec3(0), 15);
      }
    }
  }
  return s;
}

}  // namespace

Result<Rig> make_humanoid_rig(const std::vector<std::pair<std::string, glm::dvec3>>& positions_mm,
                              const std::string& name, const std::string& source) {
  Rig rig;
  rig.name = name;
  rig.source = source;
  auto position = [&](const std::string& joint) -> const glm::dvec3* {
    for (const auto& [n, p] : positions_mm)
      if (n == joint) return &p;
    return nullptr;
  };
  for (const JointSpec& spec : humanoid_specs()) {
    const glm::dvec3* p = position(spec.name);
    if (!p) return fail(ErrorCode::InvalidArgument, source, ": no position for joint '", spec.name, "'");
    if (!finite(*p)) return fail(ErrorCode::InvalidArgument, source, ": joint '", spec.name, "' position is not finite");
    Joint j;
    j.name = spec.name;
    j.parent = spec.parent.empty() ? -1 : rig.skeleton.find(spec.parent);
    SVX_CHECK(spec.parent.empty() || j.parent >= 0, "parent ", spec.parent, " of ", spec.name, " not defined before it");
    const glm::dvec3 parent_pos = j.parent < 0 ? glm::dvec3(0.0) : *position(rig.skeleton.joints[size_t(j.parent)].name);
    j.rest_translation = *p - parent_pos;
    j.inverse_bind = glm::translate(glm::dmat4(1.0), -*p);
    j.limits.enabled = j.parent >= 0;  // the root's orientation is the pose's root transform
    j.limits.min_deg = spec.min_deg;
    j.limits.max_deg = spec.max_deg;
    j.radius_mm = spec.radius_mm;
    rig.skeleton.joints.push_back(j);
  }
  SVX_TRY(rig.skeleton.validate());
  return rig;
}

std::vector<std::string> humanoid_joint_names() {
  std::vector<std::string> out;
  for (const JointSpec& s : humanoid_specs()) out.push_back(s.name);
  return out;
}

Result<Rig> make_phantom_rig() {
  std::vector<std::pair<std::string, glm::dvec3>> pos;
  for (const PhantomJoint& j : phantom_joints()) pos.emplace_back(j.name, j.position_mm);
  auto rig = make_humanoid_rig(pos, "phantom", "generated: sonovox rig make-phantom (engine/volume/phantom_anatomy.cpp joints)");
  if (!rig) return rig;
  rig->breathing = BreathingDesc{};  // defaults; heights and trunk derived from the joints
  return rig;
}

}  // namespace sonovox
