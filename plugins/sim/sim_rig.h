#pragma once
// The simulator's posed body: the rig, its pose (presets from assets/poses, per-joint rotation), breathing
// (on/off, period) and the posed -> rest mapping mode, with the skinned display meshes kept in step; the
// scan session (which the SimRig gives the rig) keeps the mapper and the scanner's mapping. Failing calls leave the last good state and put their message in `error`
// (the window shows it) instead of stopping the simulator.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "sonovox/render/body_scene.h"
#include "sonovox/render/posed_scene.h"
#include "sonovox/rig/mapping.h"
#include "sonovox/rig/posed_body.h"
#include "sonovox/session/scan_session.h"

namespace sonovox::sim {

// The shipped pose presets (assets/poses, embedded in the engine).
const std::vector<std::string>& pose_presets();

struct SimRigOptions {
  std::string pose = "rest";
  MappingMode mapping = MappingMode::Inverse;
  bool breathing = false;
  double period_s = 0.0;  // 0: the rig's own (rig.breathing.period_s, 4 s by default)
  bool tissues = true;    // skin the tissue layers too
};

class SimRig {
 public:
  // Loads the rig, poses the session's body with it (ScanSession::attach_rig); `session` must outlive this.
  static Result<std::unique_ptr<SimRig>> create(const std::string& rig_spec, ScanSession& session,
                                                const SimRigOptions& options);
  // The display body the 3D view's meshes are made from (BodySceneDesc::display).
  Result<const DisplayBody*> display() { return posed().display(); }
  // Skins `meshes` (made from display()) from now on; before the first frame. `meshes` must outlive this.
  Status attach(gpu::Context& ctx, const render::BodyScene& meshes);

  // Advances breathing by dt and, when anything changed, re-poses the body through the session (which
  // rebuilds the mapper and the scanner's mapping). needs_skin() tells whether the display meshes must be re-skinned.
  void advance(double dt_s);
  bool needs_skin() const { return needs_skin_; }
  // Records the re-skinning (when needed) before the renderer's pass.
  Status record_skin(VkCommandBuffer cmd);
  void fill(const render::BodyScene& meshes, render::Scene& scene) const { scene_->fill(meshes, scene); }
  // The probe placed on the posed skin: moved along its beam to the first posed point inside the body.
  Result<ProbePlacement> snap(const ProbePlacement& from, double search_mm) const;

  Status select_pose(const std::string& name);
  Status set_mapping(MappingMode mode);
  void toggle_breathing() { breathing_ = !breathing_; }
  void set_period(double period_s) { period_s_ = period_s; }
  // The ImGui "Body" controls (pose presets, joint rotation, breathing, mapping); call inside a window.
  void draw_ui();

  const std::string& error() const { return error_; }
  bool breathing() const { return breathing_; }
  double phase() const { return phase_; }
  const Pose& pose() const { return pose_; }
  MappingMode mapping_mode() const { return mode_; }
  // The rest pose without breathing maps posed = rest: the Scanner then skips the mapping pass.
  bool mapping_is_identity() const { return session_->mapping_is_identity(); }
  const PosedBody& posed() const { return *session_->posed(); }
  PosedBody& posed() { return *session_->posed(); }
  double last_update_ms() const { return last_update_ms_; }

 private:
  SimRig() = default;
  void select_joint(int index);
  Status apply(const Pose& candidate);

  ScanSession* session_ = nullptr;
  std::optional<render::PosedScene> scene_;
  bool tissues_ = true;
  Pose pose_;
  int preset_ = 0;
  std::vector<int> joints_;      // the poseable joints (the combo's entries)
  int joint_ = 0;                // index into joints_
  glm::vec3 euler_deg_{0.0f};    // the selected joint's rotation, as the sliders show it
  bool breathing_ = false;
  double period_s_ = 4.0;
  double phase_ = 0.0;
  MappingMode mode_ = MappingMode::Inverse;
  BreathModel model_ = BreathModel::OrganMotion;
  bool dirty_ = true;
  bool needs_skin_ = true;
  std::string error_;
  ErrorCode error_code_ = ErrorCode::InvalidArgument;  // kind of the pose/mapping error in error_
  double last_update_ms_ = 0.0;
};

}  // namespace sonovox::sim
