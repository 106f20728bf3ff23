// Look-at and orbit cameras with Vulkan clip conventions.
#include "sonovox/render/camera.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace sonovox::render {
namespace {

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
constexpr double kDeg = 3.14159265358979323846 / 180.0;

}  // namespace

Status validate(const Camera& c) {
  if (!finite(c.eye_mm) || !finite(c.target_mm) || !finite(c.up)) {
    return fail(ErrorCode::InvalidArgument, "camera: eye, target and up must be finite");
  }
  const glm::dvec3 dir = c.target_mm - c.eye_mm;
  if (glm::length(dir) < 1e-6) return fail(ErrorCode::InvalidArgument, "camera: eye and target are the same point");
  if (glm::length(c.up) < 1e-9) return fail(ErrorCode::InvalidArgument, "camera: up is the zero vector");
  if (glm::length(glm::cross(glm::normalize(dir), glm::normalize(c.up))) < 1e-6) {
    return fail(ErrorCode::InvalidArgument, "camera: up (", c.up.x, ",", c.up.y, ",", c.up.z,
                ") is parallel to the view direction");
  }
  if (!(c.fov_y_deg > 1.0 && c.fov_y_deg < 170.0)) {
    return fail(ErrorCode::InvalidArgument, "camera: fov_y_deg ", c.fov_y_deg, " outside (1, 170)");
  }
  if (!(c.near_mm > 0.0 && c.far_mm > c.near_mm)) {
    return fail(ErrorCode::InvalidArgument, "camera: need 0 < near (", c.near_mm, ") < far (", c.far_mm, ")");
  }
  return ok_status();
}

glm::mat4 view_matrix(const Camera& c) { return glm::mat4(glm::lookAtRH(c.eye_mm, c.target_mm, c.up)); }

glm::mat4 projection_matrix(const Camera& c, double aspect) {
  glm::dmat4 p = glm::perspectiveRH_ZO(c.fov_y_deg * kDeg, aspect, c.near_mm, c.far_mm);
  p[1][1] = -p[1][1];  // Vulkan clip space: y down
  return glm::mat4(p);
}

glm::mat4 view_projection(const Camera& c, double aspect) { return projection_matrix(c, aspect) * view_matrix(c); }

Camera frame_box(const glm::dvec3& lo, const glm::dvec3& hi, double aspect) {
  Camera c;
  const glm::dvec3 centre = 0.5 * (lo + hi);
  const double half_h = 0.5 * (hi.z - lo.z), half_w = 0.5 * (hi.y - lo.y);
  const double half = std::max({half_h, half_w / std::max(aspect, 1e-3), 1.0});
  const double dist = half / std::tan(0.5 * c.fov_y_deg * kDeg) / 0.9 + 0.5 * (hi.x - lo.x);
  c.target_mm = centre;
  c.eye_mm = centre + glm::dvec3(dist, 0.0, 0.0);
  c.near_mm = std::max(1.0, dist * 0.05);
  c.far_mm = dist * 4.0 + 1000.0;
  return c;
}

Camera OrbitCamera::camera() const {
  Camera c;
  const double yaw = yaw_deg * kDeg, pitch = pitch_deg * kDeg;
  const glm::dvec3 dir(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
  c.target_mm = target_mm;
  c.eye_mm = target_mm + distance_mm * dir;
  c.up = {0.0, 0.0, 1.0};
  c.fov_y_deg = fov_y_deg;
  c.near_mm = std::max(1.0, distance_mm * 0.02);
  c.far_mm = distance_mm * 6.0 + 2000.0;
  return c;
}

void OrbitCamera::orbit(double dyaw, double dpitch) {
  yaw_deg = std::fmod(yaw_deg + dyaw, 360.0);
  pitch_deg = std::clamp(pitch_deg + dpitch, -89.0, 89.0);
}

void OrbitCamera::zoom(double factor) {
  if (std::isfinite(factor) && factor > 0) distance_mm = std::clamp(distance_mm * factor, 50.0, 20000.0);
}

void OrbitCamera::pan(double right_mm, double up_mm) {
  const Camera c = camera();
  const glm::dvec3 fwd = glm::normalize(c.target_mm - c.eye_mm);
  const glm::dvec3 right = glm::normalize(glm::cross(fwd, c.up));
  const glm::dvec3 up = glm::cross(right, fwd);
  target_mm += right * right_mm + up * up_mm;
}

OrbitCamera OrbitCamera::from(const Camera& c) {
  OrbitCamera o;
  o.target_mm = c.target_mm;
  const glm::dvec3 d = c.eye_mm - c.target_mm;
  o.distance_mm = std::max(glm::length(d), 1.0);
  o.yaw_deg = std::atan2(d.y, d.x) / kDeg;
  o.pitch_deg = std::asin(std::clamp(d.z / o.distance_mm, -1.0, 1.0)) / kDeg;
  o.fov_y_deg = c.fov_y_deg;
  return o;
}

}  // namespace sonovox::render
