#pragma once
// The posed-body options shared by slice, scan, render and batch:
//   --rig RIG.gltf|phantom|austinman  --pose POSE.json|NAME  --breath PHASE  --breath-model organ|bone|none
//   --mapping sphere|hull|inverse
// Without --rig, --pose/--breath on the built-in phantom use its own rig ("phantom"); on other bodies they
// are an error that asks for --rig.
#include <optional>
#include <string>
#include <vector>

#include "cli_util.h"
#include "sonovox/rig/posed_body.h"
#include "sonovox/session/scan_session.h"

namespace sonovox::cli {

inline const std::vector<std::string> kRigOptions = {"--rig", "--pose", "--breath", "--breath-model", "--mapping"};

struct RigRequest {
  std::string rig;   // empty: no rig (rest pose, identity mapping)
  std::string pose;  // empty: rest
  BreathState breath{.phase = 0.0, .model = BreathModel::OrganMotion};
  MappingMode mapping = MappingMode::Inverse;
  bool active() const { return !rig.empty(); }
};

// `body_spec` is the BODY argument (to pick the phantom's default rig).
Result<RigRequest> parse_rig_options(const Args& args, const std::string& body_spec);
// The posed body of a request (rig loaded, ownership field built, pose and breathing set).
Result<PosedBody> make_posed_body(const LabelVolume& body, const RigRequest& request);
// The scan session of a request: the body at rest (no rig), or posed, breathing and mapped as asked.
Result<ScanSession> make_scan_session(gpu::Context& ctx, const LabelVolume& body, const RigRequest& request);

}  // namespace sonovox::cli
