// The posed -> rest mapping on the CPU: the reference of shaders/rig_map.comp for all three methods.
#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/glm.hpp>

#include "rig_map_internal.h"
#include "sonovox/enum_names.h"
#include "rig_skin_internal.h"
#include "sonovox/rig/skinning.h"

namespace sonovox {
namespace rig_map_internal {
namespace {

bool is_relative(const Skeleton& s, int a, int b) {
  return s.joints[size_t(a)].parent == b || s.joints[size_t(b)].parent == a;
}

glm::dmat4 blended_matrix(const Deformation& d, const JointWeights& w) {
  glm::dmat4 a(0.0);
  for (int i = 0; i < w.count; ++i) a += double(w.weights[size_t(i)]) * d.skinning[w.joints[size_t(i)]];
  return a;
}

bool near_bend(const std::vector<MapJoint>& joints, const glm::dvec3& p_mm) {
  for (const MapJoint& m : joints)
    if (m.bend_radius_mm > 0.0 && glm::length(p_mm - m.posed_head_mm) < m.bend_radius_mm) return true;
  return false;
}

}  // namespace

std::vector<MapJoint> map_joints(const OwnershipField& field, const Deformation& deformation,
                                 const std::vector<double>& reach_mm) {
  const Skeleton& s = field.skeleton();
  std::vector<MapJoint> out(s.joints.size());
  const auto geometry = rig_internal::joint_geometry(s);  // blend radii (no skinning matrices needed)
  for (size_t j = 0; j < out.size(); ++j) {
    MapJoint& m = out[j];
    m.skinning = deformation.skinning[j];
    m.inverse = glm::inverse(m.skinning);
    m.rest_head_mm = s.rest_position_mm(int(j));
    m.rest_tail_mm = joint_tail(s, int(j));
    m.posed_head_mm = glm::dvec3(m.skinning * glm::dvec4(m.rest_head_mm, 1.0));
    m.posed_tail_mm = glm::dvec3(m.skinning * glm::dvec4(m.rest_tail_mm, 1.0));
    m.reach_mm = j < reach_mm.size() ? reach_mm[j] : 0.0;
    const int parent = s.joints[j].parent;
    if (parent >= 0) {
      // the rotation of this bone relative to its parent (columns normalised: breathing scales the chest)
      glm::dmat3 rel(glm::inverse(deformation.skinning[size_t(parent)]) * m.skinning);
      for (int c = 0; c < 3; ++c) rel[c] = glm::normalize(rel[c]);
      const double angle = std::acos(std::clamp(0.5 * (rel[0][0] + rel[1][1] + rel[2][2] - 1.0), -1.0, 1.0));
      if (angle > glm::radians(double(gpu::shader::kRigMapBendDeg)))
        m.bend_radius_mm = double(gpu::shader::kRigMapBendZone) * double(geometry[j].head_radius.w);
    }
  }
  return out;
}

glm::dvec3 forward_point(const OwnershipField& field, const Deformation& deformation, const glm::dvec3& q_mm,
                         int* owner) {
  const int o = field.owner_at_world(q_mm);
  if (owner) *owner = o;
  return o < 0 ? q_mm : forward_as_owner(field, deformation, o, q_mm);
}

glm::dvec3 forward_as_owner(const OwnershipField& field, const Deformation& deformation, int owner,
                            const glm::dvec3& q_mm) {
  const JointWeights w = field.weights_for_owner(owner, q_mm);
  const glm::dvec3 b = q_mm + breath_offset(deformation.breath, q_mm);
  return glm::dvec3(blended_matrix(deformation, w) * glm::dvec4(b, 1.0));
}

// Fixed-point refinement of q from a candidate bone's inverse: q <- A(q)^-1 p - breath(q).
glm::dvec3 fixed_point(const OwnershipField& field, const Deformation& deformation, int candidate,
                       const glm::dvec3& p_mm, glm::dvec3 q, int iterations) {
  for (int it = 0; it < iterations; ++it) {
    // Outside the body (a start that the bend moved out of the rest body, e.g. the stretched side of a
    // joint) the candidate's own blend zones still say how q moves: weigh it as if the candidate owned it.
    const int o = field.owner_at_world(q);
    const JointWeights w = field.weights_for_owner(o >= 0 ? o : candidate, q);
    const glm::dvec3 r = glm::dvec3(glm::inverse(blended_matrix(deformation, w)) * glm::dvec4(p_mm, 1.0));
    const glm::dvec3 next = r - breath_offset(deformation.breath, q);
    const double step = glm::length(next - q);
    q = next;
    if (step < double(gpu::shader::kRigMapFixedPointStepVoxels) * field.owners().voxel_mm()) break;
  }
  return q;
}

// Damped Newton steps on F(q) - p with a finite-difference Jacobian; returns the residual. F(q) is carried
// from the accepted line-search point to the next step.
double newton(const OwnershipField& field, const Deformation& deformation, const glm::dvec3& p_mm, glm::dvec3& q,
              double res, double accept_mm, int steps) {
  glm::dvec3 f0 = forward_point(field, deformation, q);
  for (int it = 0; it < steps && res > accept_mm; ++it) {
    const double h = 0.25 * field.owners().voxel_mm();
    glm::dmat3 jac;
    for (int c = 0; c < 3; ++c) {
      glm::dvec3 dq(0.0);
      dq[c] = h;
      jac[c] = (forward_point(field, deformation, q + dq) - f0) / h;
    }
    if (!(std::abs(glm::determinant(jac)) > 1e-9)) break;
    const glm::dvec3 step = glm::inverse(jac) * (p_mm - f0);
    bool improved = false;
    for (double t = 1.0; t >= 1.0 / 16.0; t *= 0.5) {
      const glm::dvec3 qn = q + t * step;
      const glm::dvec3 fn = forward_point(field, deformation, qn);
      const double rn = glm::length(fn - p_mm);
      if (rn < res) {
        q = qn;
        f0 = fn;
        res = rn;
        improved = true;
        break;
      }
    }
    if (!improved) break;
  }
  return res;
}

InverseResult invert_point(const OwnershipField& field, const Deformation& deformation,
                           const std::vector<MapJoint>& joints, const InverseOptions& options,
                           const glm::dvec3& p_mm) {
  const double accept_mm = options.accept_voxels * field.owners().voxel_mm();
  // Candidate bones: those whose posed bone segment is within reach of p, nearest (relative to the reach)
  // first. Shader rig_map.comp keeps the same order and the same ties (lower joint index first).
  struct Candidate {
    double score;
    int joint;
  };
  std::vector<Candidate> cands;
  for (size_t j = 0; j < joints.size(); ++j) {
    const MapJoint& m = joints[j];
    if (m.reach_mm <= 0.0) continue;
    const double d = segment_distance(m.posed_head_mm, m.posed_tail_mm, p_mm);
    if (d > m.reach_mm + kReachMarginMm) continue;
    cands.push_back({d / (m.reach_mm + kReachMarginMm), int(j)});
  }
  std::stable_sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) { return a.score < b.score; });
  if (int(cands.size()) > options.max_candidates) cands.resize(size_t(options.max_candidates));

  // Pass 1: each candidate whose inverse lands in its own or a relative's voxels, refined by the fixed
  // point; the first that maps back onto p wins. When none lands in the body and p lies in a bent
  // joint's zone, the candidates whose inverse lands outside the body are refined the same way (the
  // outer side of a bend stretches tissue away from where either bone's rigid inverse looks); they do
  // not feed pass 2, Newton from the best of pass 1 (fast-turning blends).
  // An accepted point, refined towards the convergence target (it stays accepted: Newton only improves).
  const double converge_mm = options.converge_voxels * field.owners().voxel_mm();
  auto accepted = [&](glm::dvec3 q, double res, int joint) -> InverseResult {
    if (res > converge_mm && options.polish_steps > 0) {
      glm::dvec3 qn = q;
      const double rn = newton(field, deformation, p_mm, qn, res, converge_mm, options.polish_steps);
      int owner = -1;
      forward_point(field, deformation, qn, &owner);
      if (owner >= 0 && rn < res) {
        q = qn;
        res = rn;
      }
    }
    return {.inside = true, .rest = q, .residual_mm = res, .candidate = joint};
  };
  InverseResult best;
  best.residual_mm = std::numeric_limits<double>::infinity();
  const size_t n = cands.size();
  for (size_t ci = 0; ci < 2 * n; ++ci) {
    const bool outside_start = ci >= n;
    const Candidate& c = cands[outside_start ? ci - n : ci];
    if (outside_start && (best.candidate >= 0 || !near_bend(joints, p_mm))) break;
    const glm::dvec3 q0 = glm::dvec3(joints[size_t(c.joint)].inverse * glm::dvec4(p_mm, 1.0));
    // The candidate can only be the answer where it has influence: its own voxels or a neighbour's.
    const int o0 = field.owner_at_world(q0);
    if (outside_start ? o0 >= 0 : (o0 < 0 || !(o0 == c.joint || is_relative(field.skeleton(), o0, c.joint))))
      continue;
    const glm::dvec3 q = fixed_point(field, deformation, c.joint, p_mm, q0, options.iterations);
    int owner = -1;
    const double res = glm::length(forward_point(field, deformation, q, &owner) - p_mm);
    if (owner < 0) continue;
    if (!outside_start && res < best.residual_mm) {
      best.rest = q;
      best.residual_mm = res;
      best.candidate = c.joint;
    }
    if (res <= accept_mm) return accepted(q, res, c.joint);
  }
  if (best.candidate >= 0 && options.newton_steps > 0) {
    glm::dvec3 q = best.rest;
    const double res = newton(field, deformation, p_mm, q, best.residual_mm, accept_mm, options.newton_steps);
    int owner = -1;
    forward_point(field, deformation, q, &owner);
    if (owner >= 0 && res < best.residual_mm) {
      best.rest = q;
      best.residual_mm = res;
    }
    if (best.residual_mm <= accept_mm) return accepted(best.rest, best.residual_mm, best.candidate);
  }
  return best;
}

}  // namespace rig_map_internal

using namespace rig_map_internal;

constexpr EnumName<MappingMode> kMappingModes[] = {
    {MappingMode::Sphere, "sphere"}, {MappingMode::Hull, "hull"}, {MappingMode::Inverse, "inverse"}};

std::string_view mapping_mode_name(MappingMode mode) { return enum_name(kMappingModes, mode); }

Result<MappingMode> parse_mapping_mode(std::string_view name) { return parse_enum(kMappingModes, name, "mapping"); }

RestMapper::RestMapper(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RestMapper::RestMapper(RestMapper&&) noexcept = default;
RestMapper& RestMapper::operator=(RestMapper&&) noexcept = default;
RestMapper::~RestMapper() = default;

Result<RestMapper> RestMapper::create(const OwnershipField& field, const Deformation& deformation, MappingMode mode,
                                      const SkinnedMesh* skin, const InverseOptions& options,
                                      std::shared_ptr<const MappingRestData> rest) {
  const size_t n = field.skeleton().joints.size();
  if (deformation.skinning.size() != n)
    return fail(ErrorCode::InvalidArgument, "mapping: the deformation has " +
                                                std::to_string(deformation.skinning.size()) +
                                                " skinning matrices, the rig " + std::to_string(n) + " joints");
  if (options.iterations < 1 || options.iterations > 64 || options.max_candidates < 1 || options.max_candidates > 8 ||
      options.newton_steps < 0 || options.newton_steps > 32 ||
      !(options.accept_voxels > 0.0))
    return fail(ErrorCode::InvalidArgument, "mapping: inverse options out of range (iterations 1..64, "
                                            "max_candidates 1..8, newton_steps 0..32, accept_voxels > 0)");
  auto impl = std::make_unique<Impl>();
  impl->field = &field;
  impl->deformation = deformation;
  impl->mode = mode;
  impl->options = options;
  if (!rest || rest->field != &field) {
    auto data = std::make_shared<MappingRestData>();
    data->field = &field;
    data->stats = gather_field_stats(field);
    rest = std::move(data);
  }
  impl->rest = rest;
  impl->joints = map_joints(field, deformation, rest->stats.reach_mm);
  if (mode == MappingMode::Sphere) impl->spheres = rest->stats.spheres;
  if (mode == MappingMode::Hull) {
    if (!skin) return fail(ErrorCode::InvalidArgument, "mapping 'hull' needs the rig's skin mesh with weights");
    auto hulls = build_bone_hulls(*skin, deformation, field);
    if (!hulls) return hulls.error();
    impl->hulls = std::move(*hulls);
  }
  return RestMapper(std::move(impl));
}

MappingMode RestMapper::mode() const { return impl_->mode; }
std::shared_ptr<const MappingRestData> RestMapper::rest_data() const { return impl_->rest; }
const std::vector<BoneSphere>& RestMapper::spheres() const { return impl_->spheres; }
const std::vector<BoneHull>& RestMapper::hulls() const { return impl_->hulls; }
const Deformation& RestMapper::deformation() const { return impl_->deformation; }
const OwnershipField& RestMapper::field() const { return *impl_->field; }
const InverseOptions& RestMapper::options() const { return impl_->options; }

glm::dvec3 RestMapper::forward(const glm::dvec3& rest_mm) const {
  return forward_point(*impl_->field, impl_->deformation, rest_mm);
}

glm::dvec3 RestMapper::map_as_owner(const glm::dvec3& posed_mm, int owner, const glm::dvec3& start_mm) const {
  const Impl& m = *impl_;
  glm::dvec3 q = start_mm;
  for (int it = 0; it < 64; ++it) {
    const JointWeights w = m.field->weights_for_owner(owner, q);
    const glm::dvec3 next = glm::dvec3(glm::inverse(blended_matrix(m.deformation, w)) * glm::dvec4(posed_mm, 1.0)) -
                            breath_offset(m.deformation.breath, q);
    const double step = glm::length(next - q);
    q = next;
    if (step < 1e-9) break;
  }
  return q;
}

std::optional<glm::dvec3> RestMapper::map(const glm::dvec3& p) const {
  const Impl& m = *impl_;
  if (m.mode == MappingMode::Inverse) {
    const InverseResult r = invert_point(*m.field, m.deformation, m.joints, m.options, p);
    if (!r.inside) return std::nullopt;
    return r.rest;
  }
  int joint = -1;
  if (m.mode == MappingMode::Sphere) {
    double best = std::numeric_limits<double>::infinity();
    for (const BoneSphere& s : m.spheres) {
      const glm::dvec3 c = glm::dvec3(m.joints[size_t(s.joint)].skinning * glm::dvec4(s.center_mm, 1.0));
      const double rel = glm::length(p - c) / s.radius_mm;
      if (rel <= 1.0 && rel < best) {
        best = rel;
        joint = s.joint;
      }
    }
  } else {
    double best = -std::numeric_limits<double>::infinity();
    for (const BoneHull& h : m.hulls) {
      if (glm::length(p - h.center_mm) > h.bound_radius_mm) continue;
      double depth = std::numeric_limits<double>::infinity();
      for (const glm::dvec4& pl : h.planes) depth = std::min(depth, pl.w - glm::dot(glm::dvec3(pl), p));
      if (depth >= 0.0 && depth > best) {
        best = depth;
        joint = h.joint;
      }
    }
  }
  if (joint < 0) return std::nullopt;
  return glm::dvec3(m.joints[size_t(joint)].inverse * glm::dvec4(p, 1.0));
}

}  // namespace sonovox
