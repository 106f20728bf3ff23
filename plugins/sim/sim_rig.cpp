// The simulator's posed body (see sim_rig.h).
#include "sim_rig.h"

#include <chrono>
#include <cmath>

#include "imgui.h"

namespace sonovox::sim {

const std::vector<std::string>& pose_presets() {
  static const std::vector<std::string> kPresets = {"rest", "arms_raised_90", "arm_forward",
                                                    "knee_bent_60", "sitting", "torso_twist_30"};
  return kPresets;
}

Result<std::unique_ptr<SimRig>> SimRig::create(gpu::Context& ctx, const LabelVolume& body,
                                               const render::BodyScene& meshes, const std::string& rig_spec,
                                               Scanner& scanner, const SimRigOptions& o) {
  auto rig = load_rig_spec(rig_spec);
  if (!rig) return rig.error();
  std::unique_ptr<SimRig> r(new SimRig());
  r->body_ = &body;
  r->period_s_ = o.period_s > 0 ? o.period_s : rig->breathing.period_s;
  r->breathing_ = o.breathing;
  r->mode_ = o.mapping;
  auto posed = PosedBody::create(body, std::move(*rig));
  if (!posed) return posed.error();
  r->posed_.emplace(std::move(*posed));
  auto ps = render::PosedScene::create(ctx, meshes, *r->posed_, {.tissues = o.tissues && !meshes.layers().empty()});
  if (!ps) return ps.error();
  r->scene_.emplace(std::move(*ps));
  auto mapping = RigPointMapping::create(ctx, r->posed_->field());
  if (!mapping) return mapping.error();
  r->mapping_ = std::shared_ptr<RigPointMapping>(std::move(*mapping));
  r->identity_ = std::make_shared<IdentityMapping>();
  r->scanner_ = &scanner;
  scanner.set_mapping(r->mapping_);
  const Skeleton& sk = r->posed_->rig().skeleton;
  for (int j = 0; j < int(sk.joints.size()); ++j) {
    const JointLimits& l = sk.joints[size_t(j)].limits;
    const bool frozen = l.enabled && l.min_deg == l.max_deg;  // the *_end tails
    if (!frozen) r->joints_.push_back(j);
  }
  if (Status s = r->select_pose(o.pose); !s) return s.error();
  r->advance(0.0);
  if (!r->error_.empty()) return fail(r->error_code_, r->error_);  // the first pose update failed
  return r;
}

Status SimRig::apply(const Pose& candidate) {
  if (Status s = check_pose(posed_->rig().skeleton, candidate); !s) return s;
  pose_ = candidate;
  dirty_ = true;
  return ok_status();
}

Status SimRig::select_pose(const std::string& name) {
  auto p = load_pose_spec(name);
  if (!p) return p.error();
  if (Status s = apply(*p); !s) return s;
  for (size_t i = 0; i < pose_presets().size(); ++i) {
    if (pose_presets()[i] == name) preset_ = int(i);
  }
  select_joint(joint_);
  error_.clear();
  return ok_status();
}

Status SimRig::set_mapping(MappingMode mode) {
  mode_ = mode;
  dirty_ = true;
  return ok_status();
}

void SimRig::select_joint(int index) {
  if (joints_.empty()) return;
  joint_ = std::clamp(index, 0, int(joints_.size()) - 1);
  const std::string& name = posed_->rig().skeleton.joints[size_t(joints_[size_t(joint_)])].name;
  auto it = pose_.rotations.find(name);
  euler_deg_ = it == pose_.rotations.end() ? glm::vec3(0.0f) : glm::vec3(euler_deg_from_quat(it->second));
}

void SimRig::advance(double dt_s) {
  if (breathing_ && dt_s > 0) {
    phase_ = std::fmod(phase_ + dt_s / std::max(period_s_, 0.1), 1.0);
    dirty_ = true;
  }
  if (!dirty_) return;
  const auto t0 = std::chrono::steady_clock::now();
  dirty_ = false;
  if (Status s = posed_->set_pose(pose_, {.phase = phase_, .model = model_}); !s) {
    error_ = "pose: " + s.error().message;
    error_code_ = s.error().code;
    return;
  }
  auto m = posed_->mapper(mode_);  // reuses the rest-pose data of the field
  if (!m) {
    error_ = "mapping: " + m.error().message;
    error_code_ = m.error().code;
    return;
  }
  if (Status s = mapping_->set(*m); !s) {
    error_ = "mapping: " + s.error().message;
    error_code_ = s.error().code;
    return;
  }
  mapper_.emplace(std::move(*m));
  needs_skin_ = true;
  // Every skinning matrix the identity and no breath: posed space is rest space.
  const Deformation& d = posed_->deformation();
  bool identity = d.breath.amount == 0.0;
  for (const glm::dmat4& mtx : d.skinning) {
    for (int c = 0; c < 4 && identity; ++c) {
      for (int k = 0; k < 4 && identity; ++k) identity = std::abs(mtx[c][k] - (c == k ? 1.0 : 0.0)) < 1e-9;
    }
  }
  if (identity != identity_active_ || !scanner_used_) {
    scanner_->set_mapping(identity ? std::shared_ptr<PointMapping>(identity_) : std::shared_ptr<PointMapping>(mapping_));
    identity_active_ = identity;
    scanner_used_ = true;
  }
  last_update_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

Status SimRig::record_skin(VkCommandBuffer cmd) {
  if (!needs_skin_) return ok_status();
  needs_skin_ = false;
  return scene_->record(cmd, posed_->deformation());
}

Result<ProbePlacement> SimRig::snap(const ProbePlacement& from, double search_mm) const {
  if (!mapper_) return fail(ErrorCode::InvalidArgument, "the posed body has no mapper yet");
  return snap_to_posed_skin(*mapper_, *body_, from, search_mm);
}

void SimRig::draw_ui() {
  const Skeleton& sk = posed_->rig().skeleton;
  ImGui::Text("rig %s, pose %s", posed_->rig().name.c_str(), pose_.name.c_str());
  std::vector<const char*> names;
  for (const std::string& n : pose_presets()) names.push_back(n.c_str());
  int preset = preset_;
  if (ImGui::Combo("pose preset", &preset, names.data(), int(names.size()))) {
    if (Status s = select_pose(pose_presets()[size_t(preset)]); !s) error_ = "pose preset: " + s.error().message;
  }
  if (!joints_.empty()) {
    std::vector<const char*> jn;
    for (int j : joints_) jn.push_back(sk.joints[size_t(j)].name.c_str());
    int sel = joint_;
    if (ImGui::Combo("joint", &sel, jn.data(), int(jn.size()))) select_joint(sel);
    glm::vec3 e = euler_deg_;
    bool changed = ImGui::SliderFloat("rot x deg", &e.x, -180, 180);
    changed |= ImGui::SliderFloat("rot y deg", &e.y, -180, 180);
    changed |= ImGui::SliderFloat("rot z deg", &e.z, -180, 180);
    if (changed) {
      Pose candidate = pose_;
      candidate.name = "custom";
      candidate.rotations[sk.joints[size_t(joints_[size_t(joint_)])].name] = quat_from_euler_deg(glm::dvec3(e));
      if (Status s = apply(candidate); !s) {
        error_ = "not applied: " + s.error().message;  // outside the joint's limits: the sliders stay
      } else {
        euler_deg_ = e;
        error_.clear();
      }
    }
  }
  ImGui::Checkbox("breathing (B)", &breathing_);
  float period = float(period_s_);
  if (ImGui::SliderFloat("breath period s", &period, 1.5f, 12.0f)) period_s_ = period;
  ImGui::Text("phase %.2f (%.0f breaths/min)", phase_, 60.0 / period_s_);
  int model = model_ == BreathModel::OrganMotion ? 0 : model_ == BreathModel::BoneScale ? 1 : 2;
  if (ImGui::Combo("breath model", &model, "organ motion\0bone scale\0none\0")) {
    model_ = model == 0 ? BreathModel::OrganMotion : model == 1 ? BreathModel::BoneScale : BreathModel::None;
    dirty_ = true;
  }
  int mode = int(mode_);
  if (ImGui::Combo("mapping", &mode, "sphere\0hull\0inverse\0")) (void)set_mapping(MappingMode(mode));
  ImGui::Text("re-pose + mapper %.1f ms", last_update_ms_);
}

}  // namespace sonovox::sim
