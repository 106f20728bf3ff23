// GPU skinning speed: milliseconds per pose update (GPU timestamps of the dispatch, median of N) for the
// marching-cubes skin mesh of a body, LBS and DQ, with breathing on; also the cost of the one-off setup
// (skin mesh, ownership field, per-vertex weights). One JSON object per body on stdout.
//   bench_skin [--runs N] [--field-mm MM] BODY...     (BODY: phantom:2, ../shared/austinman/2mm, ...)
// The rig: the phantom's own for phantom bodies, assets/rigs/austinman.gltf otherwise; poses: every
// assets/poses/*.json, each with half a breath.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sonovox/gpu/gpu.h"
#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/rig/gltf_io.h"
#include "sonovox/rig/pose.h"
#include "sonovox/rig/skinning.h"
#include "sonovox/rig/weights.h"
#include "sonovox/volume/body.h"
#include "sonovox/median.h"

using namespace sonovox;

namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string assets_dir() {
  for (const char* c : {"assets", "../assets", "../../assets"})
    if (std::filesystem::is_directory(std::string(c) + "/poses")) return c;
  return "assets";
}

Result<nlohmann::json> bench_body(gpu::Context& ctx, const std::string& spec, int runs, double field_mm) {
  auto t0 = std::chrono::steady_clock::now();
  auto body = load_body(spec);
  if (!body) return body.error();
  const double load_s = since(t0);
  const bool phantom = spec.rfind("phantom", 0) == 0;
  auto rig = phantom ? make_phantom_rig() : load_rig(assets_dir() + "/rigs/austinman.gltf");
  if (!rig) return rig.error();
  t0 = std::chrono::steady_clock::now();
  auto meshes = marching_cubes_cpu(*body, {});
  if (!meshes) return meshes.error();
  const double mesh_s = since(t0);
  SkinnedMesh skin;
  skin.mesh = std::move(meshes->layers.at(0));
  t0 = std::chrono::steady_clock::now();
  OwnershipOptions opt;
  opt.voxel_mm = field_mm > 0 ? std::max(field_mm, body->voxel_mm()) : 0.0;
  auto field = OwnershipField::build(*body, rig->skeleton, opt);
  if (!field) return field.error();
  const double field_s = since(t0);
  t0 = std::chrono::steady_clock::now();
  auto inf = skin_weights(skin.mesh, *field);
  if (!inf) return inf.error();
  skin.influences = std::move(inf).value();
  const double weights_s = since(t0);
  t0 = std::chrono::steady_clock::now();
  auto skinner = GpuSkinner::create(ctx, skin);
  if (!skinner) return skinner.error();
  const double upload_s = since(t0);
  std::vector<Deformation> poses;
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(assets_dir() + "/poses")) {
    if (e.path().extension() != ".json") continue;
    auto pose = load_pose(e.path().string());
    if (!pose) return pose.error();
    auto d = evaluate_deformation(*rig, *pose, BreathState{.phase = 0.25});
    if (!d) return d.error();
    poses.push_back(std::move(d).value());
    names.push_back(pose->name);
  }
  if (poses.empty()) return fail(ErrorCode::NotFound, "no poses in ", assets_dir(), "/poses");
  nlohmann::json out = {{"body", spec},
                        {"voxel_mm", body->voxel_mm()},
                        {"rig", rig->name},
                        {"joints", rig->skeleton.joints.size()},
                        {"vertices", skin.mesh.vertex_count()},
                        {"triangles", skin.mesh.triangle_count()},
                        {"poses", names},
                        {"runs_per_pose", runs},
                        {"field_voxel_mm", field->owners().voxel_mm()},
                        {"setup_s", {{"load", load_s}, {"skin_mesh_cpu", mesh_s}, {"ownership_field", field_s},
                                     {"skin_weights", weights_s}, {"gpu_upload", upload_s}}},
                        {"bytes_per_vertex", {{"in", 24}, {"out", 32}}}};
  for (SkinningMethod m : {SkinningMethod::LinearBlend, SkinningMethod::DualQuaternion}) {
    std::vector<double> gpu_ms, wall_ms;
    for (int r = 0; r < runs; ++r)
      for (const Deformation& d : poses) {
        const auto w0 = std::chrono::steady_clock::now();
        auto ms = skinner->update(d, m);
        if (!ms) return ms.error();
        wall_ms.push_back(since(w0) * 1e3);
        gpu_ms.push_back(*ms);
      }
    const double med = median(gpu_ms);
    out[m == SkinningMethod::LinearBlend ? "lbs" : "dq"] = {
        {"gpu_ms_median", med},
        {"gpu_ms_min", *std::min_element(gpu_ms.begin(), gpu_ms.end())},
        {"wall_ms_median", median(wall_ms)},
        {"gb_per_s", double(skin.mesh.vertex_count()) * 56.0 / (med * 1e-3) / 1e9}};
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  double field_mm = 2.0;
  std::vector<std::string> bodies;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else if (a == "--field-mm" && i + 1 < argc) field_mm = std::atof(argv[++i]);
    else bodies.push_back(a);
  }
  if (bodies.empty()) bodies = {"phantom:2"};
  auto ctx = gpu::Context::create({});
  if (!ctx) {
    std::cerr << "bench_skin: " << ctx.error().message << "\n";
    return 1;
  }
  int rc = 0;
  for (const std::string& b : bodies) {
    auto r = bench_body(*ctx, b, runs, field_mm);
    if (!r) {
      std::cerr << "bench_skin: " << b << ": " << r.error().message << "\n";
      rc = 1;
      continue;
    }
    (*r)["device"] = ctx->info().name;
    std::cout << r->dump() << std::endl;
  }
  return rc;
}
