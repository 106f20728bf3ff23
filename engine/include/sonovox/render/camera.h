#pragma once
// Cameras of the 3D view: a look-at camera (what `sonovox render --camera EYE,TARGET,UP` gives) and the
// simulator's orbit camera (orbit, zoom, pan about a target). World frame mm, +x anterior, +z up.
// Matrices are Vulkan's: clip y points down, depth 0..1 (glm's *_ZO with y flipped).
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "sonovox/result.h"

namespace sonovox::render {

struct Camera {
  glm::dvec3 eye_mm{1500.0, 0.0, 1000.0};
  glm::dvec3 target_mm{0.0, 0.0, 1000.0};
  glm::dvec3 up{0.0, 0.0, 1.0};
  double fov_y_deg = 35.0;
  double near_mm = 10.0;
  double far_mm = 10000.0;
};

// Finite vectors, eye != target, up not parallel to the view direction, 1 < fov < 170, 0 < near < far.
Status validate(const Camera& camera);
glm::mat4 view_matrix(const Camera& camera);
glm::mat4 projection_matrix(const Camera& camera, double aspect);  // aspect = width / height
glm::mat4 view_projection(const Camera& camera, double aspect);

// A camera in front of (+x) a box, looking at its centre, far enough that the box fills ~90% of the height.
Camera frame_box(const glm::dvec3& min_mm, const glm::dvec3& max_mm, double aspect = 1.0);

// Orbit about `target_mm`: yaw about +z (0 = looking from +x, the body's front), pitch up from the
// horizontal, distance from the target.
struct OrbitCamera {
  glm::dvec3 target_mm{0.0};
  double distance_mm = 1500.0;
  double yaw_deg = 0.0;
  double pitch_deg = 10.0;
  double fov_y_deg = 35.0;

  Camera camera() const;
  void orbit(double dyaw_deg, double dpitch_deg);  // pitch kept within +-89 degrees
  void zoom(double factor);                        // distance *= factor, kept in [50 mm, 20 m]
  void pan(double right_mm, double up_mm);         // moves the target in the view plane
  static OrbitCamera from(const Camera& camera);
};

}  // namespace sonovox::render
