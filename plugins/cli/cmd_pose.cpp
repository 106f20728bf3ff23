// sonovox pose BODY [--rig RIG.gltf|phantom|austinman] [--pose POSE.json|NAME] [--breath PHASE]
//              [--breath-model organ|bone|none] [--skin-only] [--gpu] [--json] --out posed.glb
// The posed, breathing body as .glb: the skin (marching cubes, automatic weights from the ownership field,
// or the rig's own skinned mesh) and every tissue layer (one glTF node each, as `sonovox mesh --all`
// writes them), each layer weighted by the ownership field at its rest vertices, as the simulator's 3D
// view poses them. Rig, pose and breathing options are the ones every body command takes (rig_options.h).
#include <chrono>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "rig_options.h"
#include "sonovox/gpu/context.h"
#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/mesh/mesh_io.h"
#include "sonovox/rig/skinning.h"
#include "sonovox/volume/body.h"

namespace sonovox::cli {

namespace {

constexpr const char* kUsage =
    "usage: sonovox pose BODY [--rig RIG.gltf|phantom|austinman] [--pose POSE.json|NAME] [--breath PHASE] "
    "[--breath-model organ|bone|none] [--skin-only] [--gpu] [--json] --out posed.glb";

struct PoseRequest {
  std::string body, out;
  RigRequest rig;
  bool gpu = false, json = false, skin_only = false;
};

Result<PoseRequest> parse_request(int argc, char** argv) {
  std::vector<std::string> options = {"--out"};
  options.insert(options.end(), kRigOptions.begin(), kRigOptions.end());
  auto args = parse_args(argc, argv, 2, {"--gpu", "--json", "--skin-only"}, options);
  if (!args) return args.error();
  PoseRequest r;
  if (args->positional.size() != 1) return fail(ErrorCode::InvalidArgument, "expected one BODY; ", kUsage);
  r.body = args->positional[0];
  const std::string* out = args->value("--out");
  if (!out) return fail(ErrorCode::InvalidArgument, "--out is required; ", kUsage);
  r.out = *out;
  std::string ext = r.out.size() >= 4 ? r.out.substr(r.out.size() - 4) : "";
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".glb") return fail(ErrorCode::InvalidArgument, "--out '", r.out, "' must end in .glb");
  auto rig = parse_rig_options(*args, r.body);
  if (!rig) return rig.error();
  r.rig = std::move(*rig);
  if (!r.rig.active()) {
    if (r.body.rfind("phantom", 0) != 0) {
      return fail(ErrorCode::InvalidArgument, "--rig RIG.gltf|NAME is required for body '", r.body,
                  "' (only the built-in phantom has a default rig); ", kUsage);
    }
    r.rig.rig = "phantom";
  }
  r.gpu = args->has("--gpu");
  r.json = args->has("--json");
  r.skin_only = args->has("--skin-only");
  return r;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int cmd_pose(int argc, char** argv) {
  auto req = parse_request(argc, argv);
  if (!req) return report("pose", req.error());
  auto body = load_body_with_progress(req->body);
  if (!body) return report("pose", body.error());
  const auto t_weights = std::chrono::steady_clock::now();
  auto posed_body = make_posed_body(*body, req->rig);  // checks the pose against the joint limits
  if (!posed_body) return report("pose", posed_body.error());
  auto layers_rest = display_layers(*posed_body, !req->skin_only);
  if (!layers_rest) return report("pose", layers_rest.error());
  nlohmann::json stats;
  stats["weights"] = posed_body->rig().skin ? "rig" : "automatic";
  const ContactCutStats cut = (*posed_body->display().value()).stats();  // built by display_layers
  stats["display_cut"] = {{"contact_pairs", cut.contact_pairs}, {"removed_voxels", cut.removed_voxels}};
  stats["rest_meshes_s"] = seconds_since(t_weights);
  const Deformation& deformation = posed_body->deformation();

  MeshSet set;
  set.voxel_mm = body->voxel_mm();
  auto t0 = std::chrono::steady_clock::now();
  std::optional<gpu::Context> ctx;
  if (req->gpu) {
    auto c = gpu::Context::create();
    if (!c) return report("pose", c.error());
    ctx.emplace(std::move(*c));
  }
  double gpu_ms = 0.0;
  for (SkinnedMesh& rest : *layers_rest) {
    PosedMesh posed;
    if (ctx) {
      auto skinner = GpuSkinner::create(*ctx, rest);
      if (!skinner) return report("pose", skinner.error());
      auto ms = skinner->update(deformation);
      if (!ms) return report("pose", ms.error());
      gpu_ms += *ms;
      auto back = skinner->read_back();
      if (!back) return report("pose", back.error());
      posed = std::move(back).value();
    } else {
      posed = skin_cpu(rest, deformation);
    }
    SurfaceMesh layer = std::move(rest.mesh);
    if (set.layers.empty()) {
      layer.name = "skin";
      if (layer.color_rgb == std::array<uint8_t, 3>{}) layer.color_rgb = {224, 172, 150};
    }
    layer.positions_mm = std::move(posed.positions_mm);
    layer.normals = std::move(posed.normals);
    set.layers.push_back(std::move(layer));
  }
  if (ctx) stats["skin_gpu_ms"] = gpu_ms;
  stats["skin_s"] = seconds_since(t0);
  if (Status st = write_mesh(set, req->out); !st) return report("pose", st.error());  // atomic (mesh_io)
  uint64_t vertices = 0, triangles = 0;
  nlohmann::json layers = nlohmann::json::array();
  for (const SurfaceMesh& m : set.layers) {
    vertices += m.vertex_count();
    triangles += m.triangle_count();
    layers.push_back({{"name", m.name}, {"vertices", m.vertex_count()}, {"triangles", m.triangle_count()}});
  }
  stats["out"] = req->out;
  stats["rig"] = req->rig.rig;
  stats["layers"] = layers;
  stats["vertices"] = vertices;
  stats["triangles"] = triangles;
  const std::string pose_name = posed_body->pose().name.empty() ? "rest" : posed_body->pose().name;
  stats["pose"] = pose_name;
  stats["breath_phase"] = req->rig.breath.phase;
  if (req->json) {
    std::cout << stats.dump(2) << "\n";
  } else {
    std::cout << "wrote " << req->out << ": pose '" << pose_name << "', " << set.layers.size()
              << " layers (skin + " << set.layers.size() - 1 << " tissues), " << vertices << " vertices, " << triangles
              << " triangles\n";
  }
  return 0;
}

}  // namespace sonovox::cli
