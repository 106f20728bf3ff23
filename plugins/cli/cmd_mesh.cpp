// sonovox mesh BODY --method cubes|greedy|mc [--skin | --label GRAY ... | --all] --out FILE.glb|.ply [--json] [--cpu]
#include <chrono>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "sonovox/gpu/context.h"
#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/mesh/mesh_io.h"
#include "sonovox/mesh/voxel_mesh.h"
#include "sonovox/volume/body.h"

namespace sonovox::cli {

namespace {

constexpr const char* kUsage =
    "usage: sonovox mesh BODY --method cubes|greedy|mc [--skin | --label GRAY ... | --all] --out FILE.glb|.ply "
    "[--json] [--cpu]";

struct MeshRequest {
  std::string body, method, out;
  LayerSelection selection;
  bool json = false, cpu = false;
};

Result<MeshRequest> parse_request(int argc, char** argv) {
  auto args = parse_args(argc, argv, 2, {"--json", "--skin", "--all", "--cpu"}, {"--method", "--label", "--out"});
  if (!args) return args.error();
  MeshRequest r;
  // "--label 84 92 ...": the values after the first land among the positionals.
  std::vector<std::string> label_values;
  for (const auto& [opt, value] : args->options) {
    if (opt == "--label") label_values.push_back(value);
  }
  if (!label_values.empty()) {
    while (args->positional.size() > 1 && !args->positional.back().empty() &&
           std::isdigit(static_cast<unsigned char>(args->positional.back()[0]))) {
      label_values.push_back(args->positional.back());
      args->positional.pop_back();
    }
  }
  if (args->positional.size() != 1) return fail(ErrorCode::InvalidArgument, "expected one BODY; ", kUsage);
  r.body = args->positional[0];
  const std::string* method = args->value("--method");
  if (!method || (*method != "cubes" && *method != "greedy" && *method != "mc")) {
    return fail(ErrorCode::InvalidArgument, "--method must be cubes, greedy or mc, got '", method ? *method : "", "'");
  }
  r.method = *method;
  const std::string* out = args->value("--out");
  if (!out) return fail(ErrorCode::InvalidArgument, "--out FILE.glb|.ply is required; ", kUsage);
  r.out = *out;
  std::string ext = r.out.size() >= 4 ? r.out.substr(r.out.size() - 4) : "";
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".glb" && ext != ".ply") return fail(ErrorCode::InvalidArgument, "--out '", r.out, "' must end in .glb or .ply");
  std::vector<uint8_t> labels;
  for (const std::string& value : label_values) {
    std::stringstream ss(value);
    std::string item;
    while (std::getline(ss, item, ',')) {
      char* end = nullptr;
      const long g = std::strtol(item.c_str(), &end, 10);
      if (item.empty() || *end || g < 1 || g > 255) {
        return fail(ErrorCode::InvalidArgument, "--label '", item, "' is not a gray value in 1..255");
      }
      labels.push_back(uint8_t(g));
    }
  }
  const int kinds = int(args->has("--skin")) + int(args->has("--all")) + int(!labels.empty());
  if (kinds != 1) return fail(ErrorCode::InvalidArgument, "give exactly one of --skin, --label GRAY ..., --all");
  r.selection = args->has("--skin") ? LayerSelection::skin_only() : LayerSelection{false, labels};
  r.json = args->has("--json");
  r.cpu = args->has("--cpu");
  return r;
}

nlohmann::json stats_json(const MeshStats& s) {
  return {{"triangles", s.triangles}, {"vertices", s.vertices}, {"watertight", s.watertight},
          {"area_mm2", s.area_mm2}, {"euler_characteristic", s.euler_characteristic}};
}

}  // namespace

int cmd_mesh(int argc, char** argv) {
  auto req = parse_request(argc, argv);
  if (!req) return report("mesh", req.error());
  auto body = load_body_with_progress(req->body);
  if (!body) return report("mesh", body.error());
  const auto hist = body->label_histogram();
  for (uint8_t g : req->selection.labels) {
    if (!hist[g]) return report("mesh", fail(ErrorCode::InvalidArgument, "--label ", int(g), ": no voxel of ", req->body, " has that label"));
  }

  Result<MeshSet> mesh = MeshSet{};
  GpuMeshTiming timing;
  bool used_gpu = false;
  std::optional<gpu::Context> ctx;
  if (req->method == "mc" && !req->cpu) {  // the device is set up before the clock starts
    auto c = gpu::Context::create();
    if (!c) return report("mesh", c.error());
    ctx.emplace(std::move(c).value());
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (req->method == "mc") {
    if (ctx) {
      mesh = marching_cubes_gpu(*ctx, *body, {req->selection}, &timing);
      used_gpu = true;
    } else {
      mesh = marching_cubes_cpu(*body, {req->selection});
    }
  } else {
    mesh = mesh_voxels(*body, {req->method == "cubes" ? VoxelMethod::Cubes : VoxelMethod::Greedy, req->selection});
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!mesh) return report("mesh", mesh.error());
  if (Status st = write_mesh(*mesh, req->out); !st) return report("mesh", st.error());

  nlohmann::json j = stats_json(mesh_stats(*mesh));
  j["method"] = req->method;
  j["seconds"] = seconds;
  if (used_gpu) {
    j["gpu_ms"] = timing.gpu_ms;
    for (const auto& [stage, ms] : timing.stages_ms) j["gpu_stages_ms"][stage] = ms;
    j["device"] = ctx->info().name;
  }
  j["out"] = req->out;
  if (!req->selection.skin) {
    nlohmann::json labels = nlohmann::json::object();
    for (const auto& l : mesh->layers) {
      nlohmann::json e = stats_json(mesh_stats(l));
      e["name"] = l.name;
      labels[std::to_string(l.label)] = e;
    }
    j["labels"] = labels;
  }
  if (req->json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << req->method << ": " << j["triangles"] << " triangles, " << j["vertices"] << " vertices, "
              << mesh->layers.size() << " layers in " << seconds << " s"
              << (used_gpu ? " (GPU " + std::to_string(timing.gpu_ms) + " ms)" : std::string()) << "\n"
              << "watertight " << (j["watertight"].get<bool>() ? "yes" : "no") << ", area " << j["area_mm2"]
              << " mm^2, Euler characteristic " << j["euler_characteristic"] << "\nwrote " << req->out << "\n";
  }
  return 0;
}

}  // namespace sonovox::cli
