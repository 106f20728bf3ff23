// Poses: JSON in and out, Euler <-> quaternion (XYZ, R = Rz * Ry * Rx, degrees) and joint-limit checks.
#include "sonovox/rig/pose.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "rig_core_math.h"

namespace sonovox {

namespace {

using nlohmann::json;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

Result<std::vector<double>> numbers(const json& v, size_t n, const std::string& where) {
  if (!v.is_array() || v.size() != n) {
    return fail(ErrorCode::InvalidArgument, where, ": expected an array of ", n, " numbers, found ", v.dump());
  }
  std::vector<double> out;
  for (size_t i = 0; i < n; ++i) {
    if (!v[i].is_number()) {
      return fail(ErrorCode::InvalidArgument, where, "[", i, "]: expected a number, found ", v[i].dump());
    }
    const double x = v[i].get<double>();
    if (!std::isfinite(x)) return fail(ErrorCode::InvalidArgument, where, "[", i, "] is not finite");
    out.push_back(x);
  }
  return out;
}

// {"euler_deg": [x, y, z]} or {"quat_wxyz": [w, x, y, z]}; `extra` names other keys the object may have.
Result<glm::dquat> parse_rotation(const json& obj, const std::string& where, const std::vector<std::string>& extra) {
  if (!obj.is_object()) return fail(ErrorCode::InvalidArgument, where, ": expected an object, found ", obj.dump());
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    const std::string& k = it.key();
    if (k != "euler_deg" && k != "quat_wxyz" && std::find(extra.begin(), extra.end(), k) == extra.end()) {
      return fail(ErrorCode::InvalidArgument, where, ": unknown key '", k, "' (expected euler_deg or quat_wxyz)");
    }
  }
  const bool has_e = obj.contains("euler_deg"), has_q = obj.contains("quat_wxyz");
  if (has_e && has_q) return fail(ErrorCode::InvalidArgument, where, ": give euler_deg or quat_wxyz, not both");
  if (has_e) {
    auto e = numbers(obj["euler_deg"], 3, where + ".euler_deg");
    if (!e) return e.error();
    return quat_from_euler_deg({(*e)[0], (*e)[1], (*e)[2]});
  }
  if (has_q) {
    auto q = numbers(obj["quat_wxyz"], 4, where + ".quat_wxyz");
    if (!q) return q.error();
    const glm::dquat r((*q)[0], (*q)[1], (*q)[2], (*q)[3]);
    const double len = glm::length(r);
    if (std::abs(len - 1.0) > 1e-3) {
      return fail(ErrorCode::InvalidArgument, where, ".quat_wxyz: not a unit quaternion (length ", len, ")");
    }
    return glm::normalize(r);
  }
  return glm::dquat(1, 0, 0, 0);
}

double wrap180(double a) {
  a = std::fmod(a + 180.0, 360.0);
  if (a < 0) a += 360.0;
  return a - 180.0;
}

// Some c + 360 k lies in [lo, hi] (tolerance tol).
bool angle_in(double c, double lo, double hi, double tol) {
  for (int k = -3; k <= 3; ++k) {
    const double v = c + 360.0 * k;
    if (v >= lo - tol && v <= hi + tol) return true;
  }
  return false;
}

}  // namespace

glm::dquat quat_from_euler_deg(const glm::dvec3& e) {
  const glm::dquat qx = glm::angleAxis(e.x * kDeg, glm::dvec3(1, 0, 0));
  const glm::dquat qy = glm::angleAxis(e.y * kDeg, glm::dvec3(0, 1, 0));
  const glm::dquat qz = glm::angleAxis(e.z * kDeg, glm::dvec3(0, 0, 1));
  return glm::normalize(qz * qy * qx);
}

glm::dvec3 euler_deg_from_quat(const glm::dquat& q) {
  const glm::dmat3 m = glm::mat3_cast(glm::normalize(q));  // m[col][row]
  const double r20 = m[0][2], r21 = m[1][2], r22 = m[2][2], r10 = m[0][1], r00 = m[0][0];
  const double cy = std::sqrt(r21 * r21 + r22 * r22);
  const double y = std::atan2(-r20, cy);
  double x, z;
  if (cy > 1e-7) {
    x = std::atan2(r21, r22);
    z = std::atan2(r10, r00);
  } else {  // gimbal lock: only x -/+ z is defined; report it all in x
    x = std::atan2(-m[2][1], m[1][1]);
    z = 0;
  }
  return glm::dvec3(x, y, z) / kDeg;
}

Result<Pose> parse_pose_json(const std::string& text, const std::string& origin) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    return fail(ErrorCode::InvalidArgument, origin, ": not valid JSON: ", e.what());
  }
  if (!doc.is_object()) return fail(ErrorCode::InvalidArgument, origin, ": the pose must be a JSON object");
  Pose pose;
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    const std::string& k = it.key();
    if (k != "name" && k != "joints" && k != "root") {
      return fail(ErrorCode::InvalidArgument, origin, ": unknown key '", k, "' (expected name, joints, root)");
    }
  }
  if (doc.contains("name")) {
    if (!doc["name"].is_string()) return fail(ErrorCode::InvalidArgument, origin, ": name must be a string");
    pose.name = doc["name"].get<std::string>();
  }
  if (doc.contains("joints")) {
    const json& joints = doc["joints"];
    if (!joints.is_object()) return fail(ErrorCode::InvalidArgument, origin, ": joints must be an object of joint names");
    for (auto it = joints.begin(); it != joints.end(); ++it) {
      const std::string where = origin + ": joint '" + it.key() + "' (joints." + it.key() + ")";
      if (it.key().empty()) return fail(ErrorCode::InvalidArgument, origin, ": joints has an empty joint name");
      auto r = parse_rotation(it.value(), where, {});
      if (!r) return r.error();
      pose.rotations[it.key()] = *r;
    }
  }
  if (doc.contains("root")) {
    const std::string where = origin + ": root";
    auto r = parse_rotation(doc["root"], where, {"translation_mm"});
    if (!r) return r.error();
    glm::dvec3 t(0.0);
    if (doc["root"].contains("translation_mm")) {
      auto v = numbers(doc["root"]["translation_mm"], 3, where + ".translation_mm");
      if (!v) return v.error();
      t = {(*v)[0], (*v)[1], (*v)[2]};
    }
    pose.root = rig_core::trs(t, *r, glm::dvec3(1.0));
  }
  return pose;
}

Result<Pose> load_pose(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(ErrorCode::NotFound, path, ": cannot open the pose file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return fail(ErrorCode::Io, path, ": read failed");
  return parse_pose_json(ss.str(), path);
}

std::string pose_to_json(const Pose& pose) {
  json doc;
  doc["name"] = pose.name;
  json joints = json::object();
  for (const auto& [name, q] : pose.rotations) {
    const glm::dvec3 e = euler_deg_from_quat(q);
    joints[name] = {{"euler_deg", {e.x, e.y, e.z}}};
  }
  doc["joints"] = joints;
  if (rig_core::max_abs_diff(pose.root, glm::dmat4(1.0)) > 0) {
    const glm::dvec3 t(pose.root[3]);
    const glm::dvec3 e = euler_deg_from_quat(glm::quat_cast(glm::dmat3(pose.root)));
    doc["root"] = {{"translation_mm", {t.x, t.y, t.z}}, {"euler_deg", {e.x, e.y, e.z}}};
  }
  return doc.dump(2) + "\n";
}

Status check_pose(const Skeleton& skeleton, const Pose& pose) {
  if (!rig_core::finite(pose.root)) return fail(ErrorCode::InvalidArgument, "pose '", pose.name, "': root transform is not finite");
  for (const auto& [name, q] : pose.rotations) {
    const std::string where = "pose '" + pose.name + "': joint '" + name + "' (joints." + name + ")";
    const int j = skeleton.find(name);
    if (j < 0) return fail(ErrorCode::InvalidArgument, where, " is not a joint of the rig");
    if (!rig_core::finite(q)) return fail(ErrorCode::InvalidArgument, where, ": rotation is not finite");
    if (std::abs(glm::length(q) - 1.0) > 1e-3) {
      return fail(ErrorCode::InvalidArgument, where, ": rotation is not a unit quaternion");
    }
    const JointLimits& lim = skeleton.joints[size_t(j)].limits;
    if (!lim.enabled) continue;
    // A rotation has two XYZ Euler forms, (x, y, z) and (x + 180, 180 - y, z + 180); it is allowed when
    // either lies inside the limits. At y = +-90 only x - z (y = +90) or x + z (y = -90) is defined.
    const double tol = 1e-3;
    const glm::dvec3 e = euler_deg_from_quat(q);
    const glm::dvec3 lo = lim.min_deg, hi = lim.max_deg;
    bool ok = false;
    if (std::abs(std::abs(e.y) - 90.0) < 1e-4) {
      const bool plus = e.y > 0;
      const double c = e.x;  // the defined combination (z was reported as 0)
      ok = angle_in(e.y, lo.y, hi.y, tol) &&
           (plus ? angle_in(c, lo.x - hi.z, hi.x - lo.z, tol) : angle_in(c, lo.x + lo.z, hi.x + hi.z, tol));
    } else {
      const glm::dvec3 alt(wrap180(e.x + 180), wrap180(180 - e.y), wrap180(e.z + 180));
      for (const glm::dvec3& c : {e, alt}) {
        ok = ok || (angle_in(c.x, lo.x, hi.x, tol) && angle_in(c.y, lo.y, hi.y, tol) && angle_in(c.z, lo.z, hi.z, tol));
      }
    }
    if (!ok) {
      std::ostringstream os;
      os << where << ": rotation (euler_deg [" << e.x << ", " << e.y << ", " << e.z << "]) is outside the joint's limits x ["
         << lo.x << ", " << hi.x << "], y [" << lo.y << ", " << hi.y << "], z [" << lo.z << ", " << hi.z << "]";
      return fail(ErrorCode::InvalidArgument, os.str());
    }
  }
  return ok_status();
}

}  // namespace sonovox
