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

Result<std::unique_ptr<SimRig>> SimRig::create(const std::string& rig_spec, ScanSession& session,
                                               const SimRigOptions& o) {
  auto rig = load_rig_spec(rig_spec);
  if (!rig) return rig.error();
  std::unique_ptr<SimRig> r(new SimRig());
  r->period_s_ = o.period_s > 0 ? o.period_s : rig->breathing.period_s;
  r->breathing_ = o.breathing;
  r->mode_ = o.mapping;
  auto posed = PosedBody::create(session.body(), std::move(*rig));
  if (!posed) return posed.error();
  SVX_TRY(session.set_mapping_mode(o.mapping));
  SVX_TRY(session.attach_rig(std::move(*posed)));
  r->session_ = &session;
  r->tissues_ = o.tissues;
  const Skeleton& sk = r->posed().rig().skeleton;
  for (int j = 0; j < int(sk.joints.size()); ++j) {
    const JointLimits& l = sk.joints[size_t(j)].limits;
    const bool frozen = l.enabled && l.min_deg == l.max_deg;  // the *_end tails
    if (!frozen) r->joints_.push_back(j);
  }
  SVX_TRY(r->select_pose(o.pose));
  r->advance(0.0);
  if (!r->error_.empty()) return fail(r->error_code_, r->error_);  // the first pose update failed
  return r;
}

Status SimRig::attach(gpu::Context& ctx, const render::BodyScene& meshes) {
  auto ps = render::PosedScene::create(ctx, meshes, posed(), {.tissues = tissues_ && !meshes.layers().empty()});
  if (!ps) return ps.error();
  scene_.emplace(std::move(*ps));
  needs_skin_ = true;
  return ok_status();
}

Status SimRig::apply(const Pose& candidate) {
  if (Status s = check_pose(posed().rig().skeleton, candidate); !s) return s;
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
  const std::string& name = posed().rig().skeleton.joints[size_t(joints_[size_t(joint_)])].name;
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
  if (mode_ != session_->mapping_mode()) {
    if (Status s = session_->set_mapping_mode(mode_); !s) {
      error_ = "mapping: " + s.error().message;
      error_code_ = s.error().code;
      return;
    }
  }
  // The session re-poses the body, builds the mapper (reusing the field's rest-pose data) and hands the
  // scanner the rig's mapping — or the identity in the rest pose without breath.
  if (Status s = session_->set_pose(pose_, {.phase = phase_, .model = model_}); !s) {
    error_ = "pose: " + s.error().message;
    error_code_ = s.error().code;
    return;
  }
  needs_skin_ = true;
  last_update_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

Status SimRig::record_skin(VkCommandBuffer cmd) {
  if (!needs_skin_ || !scene_) return ok_status();
  needs_skin_ = false;
  return scene_->record(cmd, posed().deformation());
}

Result<ProbePlacement> SimRig::snap(const ProbePlacement& from, double search_mm) const {
  return session_->snap_to_skin(from, search_mm);
}

void SimRig::draw_ui() {
  const Skeleton& sk = posed().rig().skeleton;
  ImGui::Text("rig %s, pose %s", posed().rig().name.c_str(), pose_.name.c_str());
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
