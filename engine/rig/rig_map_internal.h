#pragma once
// Private pieces of the posed -> rest mapping (engine/rig/mapping*.cpp), reachable by tests.
#include <optional>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "sonovox/rig/rig_layout.h"
#include "sonovox/rig/mapping.h"

namespace sonovox::rig_map_internal {

// Per joint: what every method needs.
struct MapJoint {
  glm::dmat4 skinning{1.0};   // rest -> posed
  glm::dmat4 inverse{1.0};    // posed -> rest
  glm::dvec3 rest_head_mm{0.0}, rest_tail_mm{0.0};    // the bone segment (joint_tail)
  glm::dvec3 posed_head_mm{0.0}, posed_tail_mm{0.0};
  double reach_mm = 0.0;      // every voxel the joint owns lies within this of its rest segment
  // When the pose bends this joint against its parent by more than kRigMapBendDeg: the radius around
  // its posed head that holds its blend zone (kRigMapBendZone x blend radius), else 0. Inside it a bend
  // can stretch tissue away from where either bone's rigid inverse looks (the outer side of a flexed hip).
  double bend_radius_mm = 0.0;
};

// The far end of a joint's bone: the mean of its children's heads, or for a leaf half its parent bone on.
glm::dvec3 joint_tail(const Skeleton& skeleton, int joint);
double segment_distance(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& p);

// Rest-pose statistics of the ownership field, gathered in one pass over its voxels.
struct FieldStats {
  std::vector<double> reach_mm;           // per joint (0 when it owns nothing)
  std::vector<BoneSphere> spheres;        // the sphere method's colliders
};
FieldStats gather_field_stats(const OwnershipField& field);

// Points of a PCA-aligned set of points: centre, unit main axis, extent along it, radial percentile.
struct AxisFit {
  glm::dvec3 center{0.0};
  glm::dvec3 axis{0, 0, 1};
  double t_min = 0.0, t_max = 0.0;
  double radius = 0.0;
};
AxisFit fit_axis(const std::vector<glm::dvec3>& points, double radial_percentile);
// Spheres of radius >= fit.radius along the fitted axis, close enough to overlap.
std::vector<BoneSphere> spheres_along(const AxisFit& fit, int joint);

// Convex hull (qhull) of points as outward planes; empty with an error for degenerate sets.
Result<BoneHull> convex_hull(const std::vector<glm::dvec3>& points, int joint);

inline constexpr double kReachMarginMm = gpu::shader::kRigMapReachMarginMm;

// The inverse mapping of one point (CPU reference of shaders/rig_map.comp).
struct InverseResult {
  bool inside = false;     // accepted: maps back onto p inside the body
  glm::dvec3 rest{0.0};
  double residual_mm = 0.0;
  int candidate = -1;      // joint whose inverse transform started the accepted iteration
};
InverseResult invert_point(const OwnershipField& field, const Deformation& deformation,
                           const std::vector<MapJoint>& joints, const InverseOptions& options,
                           const glm::dvec3& p_mm);

// F(q) with the field's weights at q; `owner` -1 means q is outside the body (F(q) = q then).
glm::dvec3 forward_point(const OwnershipField& field, const Deformation& deformation, const glm::dvec3& q_mm,
                         int* owner = nullptr);
// F(q) with `owner`'s blend weights at q, wherever q is (an owner's blend zones are defined everywhere).
glm::dvec3 forward_as_owner(const OwnershipField& field, const Deformation& deformation, int owner,
                            const glm::dvec3& q_mm);

std::vector<MapJoint> map_joints(const OwnershipField& field, const Deformation& deformation,
                                 const std::vector<double>& reach_mm);

}  // namespace sonovox::rig_map_internal

namespace sonovox {
struct MappingRestData {
  const OwnershipField* field = nullptr;
  rig_map_internal::FieldStats stats;
};
struct RestMapper::Impl {
  const OwnershipField* field = nullptr;
  Deformation deformation;
  MappingMode mode = MappingMode::Inverse;
  InverseOptions options;
  std::vector<rig_map_internal::MapJoint> joints;
  std::vector<BoneSphere> spheres;
  std::vector<BoneHull> hulls;
  std::shared_ptr<const MappingRestData> rest;
};
}  // namespace sonovox
