// Forward kinematics of a pose, the seed's bone-scale breathing and the rest-space breathing field.
#include "sonovox/rig/deformation.h"

#include <algorithm>
#include <cmath>

#include "rig_core_math.h"

namespace sonovox {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Fractions of the field's shape (mirrored in shaders/rig_breath.glsl through RigBreathGpu).
constexpr double kFullShiftAt = 0.4;    // h(z) reaches 1 this far from the pelvis to the diaphragm
constexpr double kChestFadeAt = 0.5;    // g(z) starts to fade this far from the diaphragm to top_z
constexpr double kShiftInner = 0.25, kShiftOuter = 0.9;  // w(rho): 1 inside, 0 outside
constexpr double kChestInner = 0.7, kChestOuter = 1.0;   // c(rho)

// C1 smoothstep (GLSL's definition), with e0 < e1.
double sstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

}  // namespace

double BreathState::amount() const {
  if (!std::isfinite(phase)) return 0.0;
  return 0.5 - 0.5 * std::cos(2.0 * kPi * phase);
}

Result<BreathField> make_breath_field(const Rig& rig, double amount) {
  const BreathingDesc& d = rig.breathing;
  const Skeleton& sk = rig.skeleton;
  BreathField f;
  f.amount = std::clamp(amount, 0.0, 1.0);
  f.organ_shift_mm = d.organ_shift_mm;
  f.chest_expansion_mm = d.chest_expansion_mm;
  const std::vector<glm::dmat4> world = sk.rest_world();
  auto pos = [&](const char* name, const char* why) -> Result<glm::dvec3> {
    const int j = sk.find(name);
    if (j < 0) {
      return fail(ErrorCode::InvalidArgument, "rig '", rig.name, "': breathing needs joint '", name, "' to derive ", why,
                  " (or set it in the sonovox_breathing extras)");
    }
    return glm::dvec3(world[size_t(j)][3]);
  };
  if (d.diaphragm_z_mm == 0 || d.top_z_mm == 0) {
    auto chest = pos("chest", "the diaphragm height");
    auto neck = pos("neck", "the diaphragm and neck heights");
    if (!chest) return chest.error();
    if (!neck) return neck.error();
    f.diaphragm_z_mm = d.diaphragm_z_mm != 0 ? d.diaphragm_z_mm : chest->z + 0.3 * (neck->z - chest->z);
    f.top_z_mm = d.top_z_mm != 0 ? d.top_z_mm : neck->z;
  } else {
    f.diaphragm_z_mm = d.diaphragm_z_mm;
    f.top_z_mm = d.top_z_mm;
  }
  if (d.pelvis_z_mm != 0) {
    f.pelvis_z_mm = d.pelvis_z_mm;
  } else {
    auto lower = pos("spine_lower", "the pelvis height");
    if (!lower) return lower.error();
    f.pelvis_z_mm = lower->z;
  }
  const bool need_trunk = d.trunk_half_depth_mm == 0 || d.trunk_half_width_mm == 0 ||
                          (d.trunk_center_x_mm == 0 && d.trunk_center_y_mm == 0);
  glm::dvec3 centre(d.trunk_center_x_mm, d.trunk_center_y_mm, 0);
  double half_depth = d.trunk_half_depth_mm, half_width = d.trunk_half_width_mm;
  if (need_trunk) {
    auto sl = pos("upper_arm.L", "the trunk's width"), sr = pos("upper_arm.R", "the trunk's width");
    auto hl = pos("thigh.L", "the trunk's axis"), hr = pos("thigh.R", "the trunk's axis");
    if (!sl) return sl.error();
    if (!sr) return sr.error();
    if (!hl) return hl.error();
    if (!hr) return hr.error();
    const double half_shoulders = 0.5 * glm::length(glm::dvec2(*sl - *sr));
    if (d.trunk_center_x_mm == 0 && d.trunk_center_y_mm == 0) centre = 0.25 * (*sl + *sr + *hl + *hr);
    if (half_width == 0) half_width = 0.8 * half_shoulders;
    if (half_depth == 0) half_depth = 0.6 * half_shoulders;
  }
  f.trunk_axis_point_mm = glm::dvec3(centre.x, centre.y, 0.5 * (f.pelvis_z_mm + f.top_z_mm));
  f.trunk_radius_mm = half_width;
  f.trunk_half_depth_mm = half_depth;
  const bool finite = std::isfinite(f.organ_shift_mm) && std::isfinite(f.chest_expansion_mm) &&
                      std::isfinite(f.pelvis_z_mm) && std::isfinite(f.diaphragm_z_mm) && std::isfinite(f.top_z_mm) &&
                      std::isfinite(half_width) && std::isfinite(half_depth) && rig_core::finite(centre);
  if (!finite || !(f.pelvis_z_mm < f.diaphragm_z_mm && f.diaphragm_z_mm < f.top_z_mm)) {
    return fail(ErrorCode::InvalidArgument, "rig '", rig.name, "': breathing heights must satisfy pelvis (",
                f.pelvis_z_mm, ") < diaphragm (", f.diaphragm_z_mm, ") < top (", f.top_z_mm, ") mm");
  }
  if (!(half_width > 0 && half_depth > 0)) {
    return fail(ErrorCode::InvalidArgument, "rig '", rig.name, "': the breathing trunk ellipse (", half_depth, " x ",
                half_width, " mm) must have positive half axes");
  }
  if (!(f.organ_shift_mm >= 0 && f.chest_expansion_mm >= 0)) {
    return fail(ErrorCode::InvalidArgument, "rig '", rig.name, "': organ_shift_mm and chest_expansion_mm must be >= 0");
  }
  return f;
}

glm::dvec3 breath_offset(const BreathField& f, const glm::dvec3& q) {
  if (!(f.amount > 0)) return glm::dvec3(0.0);
  const double u = (q.x - f.trunk_axis_point_mm.x) / f.trunk_half_depth_mm;
  const double v = (q.y - f.trunk_axis_point_mm.y) / f.trunk_radius_mm;
  const double rho = std::sqrt(u * u + v * v);
  const double z_full = f.pelvis_z_mm + kFullShiftAt * (f.diaphragm_z_mm - f.pelvis_z_mm);
  const double z_fade = f.diaphragm_z_mm + kChestFadeAt * (f.top_z_mm - f.diaphragm_z_mm);
  // Caudal shift of the diaphragm and the organs below it (the lungs above it stretch).
  const double h = sstep(f.pelvis_z_mm, z_full, q.z) * (1.0 - sstep(f.diaphragm_z_mm, f.top_z_mm, q.z));
  const double w = 1.0 - sstep(kShiftInner, kShiftOuter, rho);
  // The chest wall: anterior and lateral expansion, the back stays.
  const double g = sstep(z_full, f.diaphragm_z_mm, q.z) * (1.0 - sstep(z_fade, f.top_z_mm, q.z));
  const double c = 1.0 - sstep(kChestInner, kChestOuter, rho);
  const double phi = u * sstep(-0.5, 0.5, u);
  const double e = f.chest_expansion_mm * f.amount * g * c;
  return glm::dvec3(e * phi, e * v, -f.organ_shift_mm * f.amount * h * w);
}

gpu::shader::RigBreathGpu to_gpu(const BreathField& f) {
  gpu::shader::RigBreathGpu g{};
  const double z_full = f.pelvis_z_mm + kFullShiftAt * (f.diaphragm_z_mm - f.pelvis_z_mm);
  const double z_fade = f.diaphragm_z_mm + kChestFadeAt * (f.top_z_mm - f.diaphragm_z_mm);
  g.trunk = glm::vec4(float(f.trunk_axis_point_mm.x), float(f.trunk_axis_point_mm.y), float(f.trunk_half_depth_mm),
                      float(f.trunk_radius_mm));
  g.heights = glm::vec4(float(f.pelvis_z_mm), float(z_full), float(f.diaphragm_z_mm), float(f.top_z_mm));
  const bool on = f.amount > 0;
  g.amounts = glm::vec4(float(on ? f.organ_shift_mm * f.amount : 0.0), float(on ? f.chest_expansion_mm * f.amount : 0.0),
                        on ? 1.0f : 0.0f, 0.0f);
  g.chest = glm::vec4(float(z_full), float(z_fade), 0.0f, 0.0f);
  return g;
}

Result<Deformation> evaluate_deformation(const Rig& rig, const Pose& pose, const BreathState& breath) {
  const Skeleton& sk = rig.skeleton;
  SVX_TRY(check_pose(sk, pose));
  if (!std::isfinite(breath.phase)) {
    return fail(ErrorCode::InvalidArgument, "breathing phase ", breath.phase, " is not finite");
  }
  const double amount = breath.model == BreathModel::None ? 0.0 : breath.amount();
  const size_t n = sk.joints.size();
  std::vector<glm::dmat4> local(n);
  for (size_t i = 0; i < n; ++i) {
    const Joint& j = sk.joints[i];
    glm::dquat r = j.rest_rotation;
    if (auto it = pose.rotations.find(j.name); it != pose.rotations.end()) r = r * it->second;
    local[i] = rig_core::trs(j.rest_translation, glm::normalize(r), j.rest_scale);
  }
  if (breath.model == BreathModel::BoneScale && amount > 0) {
    const int chest = sk.find(rig.breathing.chest_joint);
    if (chest < 0) {
      return fail(ErrorCode::InvalidArgument, "rig '", rig.name, "': the bone-scale breathing joint '",
                  rig.breathing.chest_joint, "' is not in the skeleton");
    }
    const double k = 1.0 + rig.breathing.chest_scale * amount;
    if (!(k > 0) || !std::isfinite(k)) {
      return fail(ErrorCode::InvalidArgument, "rig '", rig.name, "': chest_scale ", rig.breathing.chest_scale,
                  " gives a non-positive bone scale");
    }
    // The chest grows about its own origin; its children's origins ride on the scaled chest (their
    // translations are scaled with it) but their own frames get 1/k, so head and arms keep their size.
    for (int c = 0; c < 3; ++c) local[size_t(chest)][c] *= k;
    for (int child : sk.children(chest)) {
      for (int c = 0; c < 3; ++c) local[size_t(child)][c] /= k;
    }
  }
  Deformation out;
  out.skinning.resize(n);
  std::vector<glm::dmat4> world(n);
  for (size_t i = 0; i < n; ++i) {
    const int p = sk.joints[i].parent;
    world[i] = p < 0 ? local[i] : world[size_t(p)] * local[i];
    out.skinning[i] = pose.root * world[i] * sk.joints[i].inverse_bind;
  }
  if (breath.model == BreathModel::OrganMotion && amount > 0) {
    auto field = make_breath_field(rig, amount);
    if (!field) return field.error();
    out.breath = *field;
  }
  return out;
}

}  // namespace sonovox
