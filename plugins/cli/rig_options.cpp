// Posed-body options of the CLI (see rig_options.h).
#include "rig_options.h"

namespace sonovox::cli {

Result<RigRequest> parse_rig_options(const Args& args, const std::string& body_spec) {
  RigRequest r;
  if (const std::string* s = args.value("--rig")) r.rig = *s;
  if (const std::string* s = args.value("--pose")) r.pose = *s;
  if (const std::string* s = args.value("--breath")) {
    auto phase = parse_number("--breath", *s);
    if (!phase) return phase.error();
    r.breath.phase = *phase;
  }
  if (const std::string* m = args.value("--breath-model")) {
    if (*m == "organ") r.breath.model = BreathModel::OrganMotion;
    else if (*m == "bone") r.breath.model = BreathModel::BoneScale;
    else if (*m == "none") r.breath.model = BreathModel::None;
    else return fail(ErrorCode::InvalidArgument, "--breath-model must be organ, bone or none, got '", *m, "'");
  }
  if (const std::string* m = args.value("--mapping")) {
    auto mode = parse_mapping_mode(*m);
    if (!mode) return fail(ErrorCode::InvalidArgument, "--mapping: ", mode.error().message);
    r.mapping = *mode;
  }
  const bool wants_rig = !r.pose.empty() || args.value("--breath") || args.value("--mapping") ||
                         args.value("--breath-model");
  if (r.rig.empty() && wants_rig) {
    if (body_spec.rfind("phantom", 0) == 0) {
      r.rig = "phantom";
    } else {
      return fail(ErrorCode::InvalidArgument, "--pose/--breath/--mapping need --rig RIG.gltf for body '", body_spec,
                  "' (only the built-in phantom has a default rig)");
    }
  }
  return r;
}

Result<PosedBody> make_posed_body(const LabelVolume& body, const RigRequest& request) {
  auto rig = load_rig_spec(request.rig);
  if (!rig) return rig.error();
  Pose pose;
  if (!request.pose.empty()) {
    auto p = load_pose_spec(request.pose);
    if (!p) return p.error();
    pose = std::move(*p);
  }
  auto posed = PosedBody::create(body, std::move(*rig));
  if (!posed) return posed.error();
  SVX_TRY(posed->set_pose(pose, request.breath));
  return posed;
}

Result<ScanSession> make_scan_session(gpu::Context& ctx, const LabelVolume& body, const RigRequest& request) {
  if (!request.active()) return ScanSession::create(ctx, body);
  auto posed = make_posed_body(body, request);
  if (!posed) return posed.error();
  return ScanSession::create(ctx, body, std::move(*posed), request.mapping);
}

}  // namespace sonovox::cli
