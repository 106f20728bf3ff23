// Colliders of the seed's mapping methods: bone spheres from the rest ownership field, convex hulls (qhull)
// from the posed skin, and the per-joint reach the inverse mapping uses to pick candidate bones.
// The one OpenVDB translation unit of the mapping code.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <glm/glm.hpp>
#include <libqhull_r/qhull_ra.h>

#include "rig_map_internal.h"
#include "sonovox/rig/skinning.h"

namespace sonovox {
namespace rig_map_internal {

AxisFit fit_axis(const std::vector<glm::dvec3>& points, double radial_percentile) {
  AxisFit fit;
  if (points.empty()) return fit;
  glm::dvec3 mean(0.0);
  for (const auto& p : points) mean += p;
  mean /= double(points.size());
  glm::dmat3 cov(0.0);
  for (const auto& p : points) {
    const glm::dvec3 d = p - mean;
    cov += glm::outerProduct(d, d);
  }
  // Power iteration for the main axis (covariance is symmetric positive semi-definite).
  glm::dvec3 axis(0.0, 0.0, 1.0);
  for (int it = 0; it < 64; ++it) {
    const glm::dvec3 next = cov * axis;
    const double len = glm::length(next);
    if (!(len > 1e-12)) break;
    axis = next / len;
  }
  std::vector<double> t, r;
  t.reserve(points.size());
  r.reserve(points.size());
  for (const auto& p : points) {
    const glm::dvec3 d = p - mean;
    const double along = glm::dot(d, axis);
    t.push_back(along);
    r.push_back(glm::length(d - along * axis));
  }
  auto pct = [](std::vector<double>& v, double q) {
    const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + long(k), v.end());
    return v[k];
  };
  fit.center = mean;
  fit.axis = axis;
  fit.t_min = pct(t, 0.02);
  fit.t_max = pct(t, 0.98);
  fit.radius = pct(r, radial_percentile);
  return fit;
}

std::vector<BoneSphere> spheres_along(const AxisFit& fit, int joint) {
  const double r = std::max(fit.radius, 5.0);
  const double length = std::max(0.0, fit.t_max - fit.t_min);
  const int n = std::max(1, int(std::ceil(length / r)) + 1);
  std::vector<BoneSphere> out;
  for (int i = 0; i < n; ++i) {
    const double t = n == 1 ? 0.5 * (fit.t_min + fit.t_max) : fit.t_min + length * double(i) / double(n - 1);
    out.push_back({joint, fit.center + t * fit.axis, r});
  }
  return out;
}

glm::dvec3 joint_tail(const Skeleton& skeleton, int joint) {
  const glm::dvec3 head = skeleton.rest_position_mm(joint);
  const std::vector<int> kids = skeleton.children(joint);
  if (!kids.empty()) {
    glm::dvec3 sum(0.0);
    for (int c : kids) sum += skeleton.rest_position_mm(c);
    return sum / double(kids.size());
  }
  const int parent = skeleton.joints[size_t(joint)].parent;
  return parent < 0 ? head : head + 0.5 * (head - skeleton.rest_position_mm(parent));
}

double segment_distance(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& p) {
  const glm::dvec3 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + t * ab));
}

FieldStats gather_field_stats(const OwnershipField& field) {
  const Skeleton& s = field.skeleton();
  const size_t n = s.joints.size();
  FieldStats stats;
  stats.reach_mm.assign(n, 0.0);
  std::vector<glm::dvec3> heads(n), tails(n);
  for (size_t j = 0; j < n; ++j) {
    heads[j] = s.rest_position_mm(int(j));
    tails[j] = joint_tail(s, int(j));
  }
  std::vector<std::vector<glm::dvec3>> samples(n);
  const LabelVolume& owners = field.owners();
  // Every owned voxel or tile: its corners bound the joint's reach; every 8th voxel (and every tile) is a
  // sample for the fits.
  auto add = [&](uint8_t v, const glm::ivec3& lo, int size) {
    if (v == kNoOwner || v > n) return;
    const size_t j = size_t(v - 1);
    const glm::ivec3 hi = lo + (size - 1);
    for (int corner = 0; corner < 8; ++corner) {
      const glm::dvec3 ijk((corner & 1) ? hi.x : lo.x, (corner & 2) ? hi.y : lo.y, (corner & 4) ? hi.z : lo.z);
      const glm::dvec3 p = owners.index_to_world(ijk);
      stats.reach_mm[j] = std::max(stats.reach_mm[j], segment_distance(heads[j], tails[j], p));
      if (size == 1) break;
    }
    if (((lo.x | lo.y | lo.z) & 1) == 0 || size > 1) samples[j].push_back(owners.index_to_world(glm::dvec3(lo)));
  };
  for (const LabelLeafView& leaf : owners.leaves()) {
    for (int off = 0; off < 512; ++off) {
      if (leaf.is_active(off)) add(leaf.labels[off], leaf.origin + glm::ivec3(off >> 6, (off >> 3) & 7, off & 7), 1);
    }
  }
  for (const LabelTileView& t : owners.tiles()) add(t.label, t.min, t.size);
  const double half_voxel = 0.87 * owners.voxel_mm();
  for (size_t j = 0; j < n; ++j) {
    if (samples[j].empty()) continue;
    stats.reach_mm[j] += half_voxel;
    auto spheres = spheres_along(fit_axis(samples[j], 0.95), int(j));
    stats.spheres.insert(stats.spheres.end(), spheres.begin(), spheres.end());
  }
  return stats;
}

Result<BoneHull> convex_hull(const std::vector<glm::dvec3>& points, int joint) {
  if (points.size() < 4)
    return fail(ErrorCode::InvalidArgument, "hull of joint " + std::to_string(joint) + ": " +
                                                std::to_string(points.size()) + " points, need at least 4");
  std::vector<coordT> coords;
  coords.reserve(points.size() * 3);
  glm::dvec3 center(0.0);
  for (const auto& p : points) {
    coords.insert(coords.end(), {p.x, p.y, p.z});
    center += p;
  }
  center /= double(points.size());
  char* err_text = nullptr;
  size_t err_len = 0;
  FILE* err = open_memstream(&err_text, &err_len);
  qhT qh_qh;
  qhT* qh = &qh_qh;
  qh_zero(qh, err);
  char options[] = "qhull";
  const int code = qh_new_qhull(qh, 3, int(points.size()), coords.data(), False, options, nullptr, err);
  BoneHull hull;
  hull.joint = joint;
  hull.center_mm = center;
  if (code == 0) {
    facetT* facet;
    FORALLfacets {
      hull.planes.push_back({facet->normal[0], facet->normal[1], facet->normal[2], -facet->offset});
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (err) std::fclose(err);
  std::string text = err_text ? std::string(err_text, err_len) : std::string();
  std::free(err_text);
  if (code != 0 || hull.planes.empty())
    return fail(ErrorCode::InvalidArgument, "hull of joint " + std::to_string(joint) + ": qhull failed (" +
                                                std::to_string(code) + "): " + text.substr(0, 200));
  for (const auto& p : points) hull.bound_radius_mm = std::max(hull.bound_radius_mm, glm::length(p - center));
  hull.bound_radius_mm += 1e-6;
  return hull;
}

}  // namespace rig_map_internal

std::vector<BoneSphere> build_bone_spheres(const OwnershipField& field) {
  return rig_map_internal::gather_field_stats(field).spheres;
}

Result<std::vector<BoneHull>> build_bone_hulls(const SkinnedMesh& skin, const Deformation& deformation,
                                               const OwnershipField& field) {
  const size_t n = field.skeleton().joints.size();
  if (skin.influences.size() != skin.mesh.positions_mm.size())
    return fail(ErrorCode::InvalidArgument, "hull colliders: the skin mesh has " +
                                                std::to_string(skin.mesh.positions_mm.size()) + " vertices but " +
                                                std::to_string(skin.influences.size()) + " influences");
  const PosedMesh posed = skin_cpu(skin, deformation);
  std::vector<std::vector<glm::dvec3>> by_joint(n);
  for (size_t v = 0; v < posed.positions_mm.size(); ++v) {
    const glm::vec4 w = skin.influences.weights[v];
    int k = 0;
    for (int i = 1; i < 4; ++i)
      if (w[i] > w[k]) k = i;
    const size_t j = skin.influences.joints[v][k];
    if (j < n) by_joint[j].push_back(glm::dvec3(posed.positions_mm[v]));
  }
  std::vector<BoneHull> hulls;
  for (size_t j = 0; j < n; ++j) {
    std::vector<glm::dvec3>& pts = by_joint[j];
    if (pts.size() < 4) continue;
    const size_t cap = 6000;  // qhull's cost and the plane count grow with the points; hulls need few
    if (pts.size() > cap) {
      std::vector<glm::dvec3> sub;
      const double stride = double(pts.size()) / double(cap);
      for (size_t i = 0; i < cap; ++i) sub.push_back(pts[size_t(double(i) * stride)]);
      pts.swap(sub);
    }
    auto hull = rig_map_internal::convex_hull(pts, int(j));
    if (!hull) continue;  // a flat patch of skin (a few coplanar vertices) has no volume to contain points
    hulls.push_back(std::move(*hull));
  }
  return hulls;
}

}  // namespace sonovox
