// sonovox pose BODY --rig RIG.gltf|phantom --pose POSE.json [--breath PHASE] [--breath-model organ|bone|none]
//              [--gpu] [--json] --out posed.glb
// The body's skin (marching cubes) with automatic weights (ownership field), posed and breathing, as .glb.
// A rig that carries its own skinned mesh is posed with that mesh and its weights instead.
#include <chrono>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "sonovox/gpu/context.h"
#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/mesh/mesh_io.h"
#include "sonovox/rig/deformation.h"
#include "sonovox/rig/gltf_io.h"
#include "sonovox/rig/pose.h"
#include "sonovox/rig/skinning.h"
#include "sonovox/rig/weights.h"
#include "sonovox/volume/body.h"

namespace sonovox::cli {

namespace {

constexpr const char* kUsage =
    "usage: sonovox pose BODY --rig RIG.gltf|phantom --pose POSE.json [--breath PHASE] "
    "[--breath-model organ|bone|none] [--gpu] [--json] --out posed.glb";

struct PoseRequest {
  std::string body, rig, pose, out;
  BreathState breath;
  bool gpu = false, json = false;
};

Result<PoseRequest> parse_request(int argc, char** argv) {
  auto args = parse_args(argc, argv, 2, {"--gpu", "--json"}, {"--rig", "--pose", "--breath", "--breath-model", "--out"});
  if (!args) return args.error();
  PoseRequest r;
  if (args->positional.size() != 1) return fail(ErrorCode::InvalidArgument, "expected one BODY; ", kUsage);
  r.body = args->positional[0];
  const std::string* rig = args->value("--rig");
  const std::string* pose = args->value("--pose");
  const std::string* out = args->value("--out");
  if (!rig || !pose || !out) return fail(ErrorCode::InvalidArgument, "--rig, --pose and --out are required; ", kUsage);
  r.rig = *rig, r.pose = *pose, r.out = *out;
  std::string ext = r.out.size() >= 4 ? r.out.substr(r.out.size() - 4) : "";
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".glb") return fail(ErrorCode::InvalidArgument, "--out '", r.out, "' must end in .glb");
  if (const std::string* b = args->value("--breath")) {
    auto phase = parse_number("--breath", *b);
    if (!phase) return phase.error();
    r.breath.phase = *phase;
  }
  if (const std::string* m = args->value("--breath-model")) {
    if (*m == "organ") r.breath.model = BreathModel::OrganMotion;
    else if (*m == "bone") r.breath.model = BreathModel::BoneScale;
    else if (*m == "none") r.breath.model = BreathModel::None;
    else return fail(ErrorCode::InvalidArgument, "--breath-model must be organ, bone or none, got '", *m, "'");
  }
  r.gpu = args->has("--gpu");
  r.json = args->has("--json");
  return r;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int cmd_pose(int argc, char** argv) {
  auto req = parse_request(argc, argv);
  if (!req) return report("pose", req.error());
  auto rig = req->rig == "phantom" ? make_phantom_rig() : load_rig(req->rig);
  if (!rig) return report("pose", rig.error());
  auto pose = load_pose(req->pose);
  if (!pose) return report("pose", pose.error());
  auto deformation = evaluate_deformation(*rig, *pose, req->breath);  // checks the pose against the limits
  if (!deformation) return report("pose", deformation.error());
  auto body = load_body(req->body, terminal_progress("loading"));
  end_progress();
  if (!body) return report("pose", body.error());

  nlohmann::json stats;
  SkinnedMesh skinned;
  if (rig->skin) {
    skinned = *rig->skin;
    stats["weights"] = "rig";
  } else {
    auto t0 = std::chrono::steady_clock::now();
    auto mesh = marching_cubes_cpu(*body, {LayerSelection::skin_only()});
    if (!mesh) return report("pose", mesh.error());
    if (mesh->layers.empty() || mesh->layers[0].positions_mm.empty()) {
      return report("pose", fail(ErrorCode::InvalidArgument, req->body, ": the body has no skin surface"));
    }
    stats["mesh_s"] = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    auto field = OwnershipField::build(*body, rig->skeleton);
    if (!field) return report("pose", field.error());
    auto influences = skin_weights(mesh->layers[0], *field);
    if (!influences) return report("pose", influences.error());
    stats["weights_s"] = seconds_since(t0);
    stats["weights"] = "automatic";
    skinned.mesh = std::move(mesh->layers[0]);
    skinned.influences = std::move(influences).value();
  }

  PosedMesh posed;
  const auto t0 = std::chrono::steady_clock::now();
  if (req->gpu) {
    auto ctx = gpu::Context::create();
    if (!ctx) return report("pose", ctx.error());
    auto skinner = GpuSkinner::create(*ctx, skinned);
    if (!skinner) return report("pose", skinner.error());
    auto ms = skinner->update(*deformation);
    if (!ms) return report("pose", ms.error());
    auto back = skinner->read_back();
    if (!back) return report("pose", back.error());
    posed = std::move(back).value();
    stats["skin_gpu_ms"] = *ms;
  } else {
    posed = skin_cpu(skinned, *deformation);
  }
  stats["skin_s"] = seconds_since(t0);

  MeshSet set;
  set.voxel_mm = body->voxel_mm();
  SurfaceMesh layer = skinned.mesh;
  layer.name = "skin";
  layer.positions_mm = std::move(posed.positions_mm);
  layer.normals = std::move(posed.normals);
  if (layer.color_rgb == std::array<uint8_t, 3>{}) layer.color_rgb = {224, 172, 150};
  set.layers.push_back(std::move(layer));
  if (Status st = write_mesh(set, req->out); !st) return report("pose", st.error());  // atomic (mesh_io)
  stats["out"] = req->out;
  stats["vertices"] = set.layers[0].vertex_count();
  stats["triangles"] = set.layers[0].triangle_count();
  stats["pose"] = pose->name;
  stats["breath_phase"] = req->breath.phase;
  if (req->json) {
    std::cout << stats.dump(2) << "\n";
  } else {
    std::cout << "wrote " << req->out << ": pose '" << pose->name << "', " << set.layers[0].vertex_count() << " vertices, "
              << set.layers[0].triangle_count() << " triangles\n";
  }
  return 0;
}

}  // namespace sonovox::cli
