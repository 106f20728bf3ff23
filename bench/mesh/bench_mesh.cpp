// One meshing measurement on a body, as JSON on stdout (bench/mesh/bench_mesh.py runs each in its own
// process so that peak RSS belongs to it alone, and puts VTK's peers beside it):
//   bench_mesh BODY mc-skin | mc-all | mc-cpu-skin | greedy-all | cubes-count | openvdb-skin
//   bench_mesh BODY export-raw OUT.raw   dense labels over the active box padded by one voxel (for VTK)
// `seconds` is the meshing alone, not the loading; peak_rss_bytes includes the loaded body
// (load_rss_bytes is the peak after loading).
#include <sys/resource.h>

#include <chrono>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/info.h>

#include "sonovox/gpu/context.h"
#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/mesh/voxel_mesh.h"
#include "sonovox/volume/body.h"
#include "volume/label_grid.h"

using namespace sonovox;

namespace {

uint64_t peak_rss_bytes() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return uint64_t(ru.ru_maxrss) * 1024;
}

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// OpenVDB's peer: tools::volumeToMesh on the body mask as a float grid (1 inside, iso 0.5), same tree
// topology as the label grid, on TBB's default arena (every core: the peer at its best). The conversion is
// not timed.
nlohmann::json openvdb_skin(const LabelVolume& body) {
  const LabelTree& labels = volume_internal::GridAccess::of(body).grid->tree();
  openvdb::FloatTree::Ptr mask(new openvdb::FloatTree(labels, 0.0f, 1.0f, openvdb::TopologyCopy()));
  openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(mask);
  grid->setTransform(volume_internal::GridAccess::of(body).grid->transform().copy());
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  const auto t0 = std::chrono::steady_clock::now();
  openvdb::tools::volumeToMesh(*grid, points, triangles, quads, 0.5, 0.0);
  const double s = since(t0);
  return {{"seconds", s}, {"triangles", triangles.size() + 2 * quads.size()}, {"vertices", points.size()},
          {"threads", tbb::info::default_concurrency()}};
}

nlohmann::json export_raw(const LabelVolume& body, const std::string& path) {
  IndexBox box = body.active_bbox();
  box.min -= 1;
  box.max += 1;
  const glm::ivec3 d = box.dims();
  std::vector<uint8_t> data(size_t(d.x) * size_t(d.y) * size_t(d.z));
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x)
        data[(size_t(z) * size_t(d.y) + size_t(y)) * size_t(d.x) + size_t(x)] = body.label_at(box.min + glm::ivec3(x, y, z));
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size()));
  return {{"dims", {d.x, d.y, d.z}}, {"voxel_mm", body.voxel_mm()}, {"raw", path}};
}

nlohmann::json mesh_json(const MeshSet& m, double seconds) {
  return {{"seconds", seconds}, {"triangles", m.triangle_count()}, {"vertices", m.vertex_count()}, {"layers", m.layers.size()}};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: bench_mesh BODY mc-skin|mc-all|mc-cpu-skin|greedy-all|cubes-count|openvdb-skin|export-raw OUT\n";
    return 2;
  }
  const std::string spec = argv[1], run = argv[2];
  auto body = load_body(spec);
  if (!body) {
    std::cerr << body.error().message << "\n";
    return 3;
  }
  const uint64_t load_rss = peak_rss_bytes();
  nlohmann::json j;
  std::optional<gpu::Context> ctx;
  if (run == "mc-skin" || run == "mc-all") {
    auto c = gpu::Context::create();
    if (!c) {
      std::cerr << c.error().message << "\n";
      return 5;
    }
    ctx.emplace(std::move(c).value());
    j["device"] = ctx->info().name;
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (ctx) {
    GpuMeshTiming timing;
    auto m = marching_cubes_gpu(*ctx, *body, {run == "mc-skin" ? LayerSelection::skin_only() : LayerSelection::all_labels()}, &timing);
    const double s = since(t0);
    if (!m) {
      std::cerr << m.error().message << "\n";
      return 1;
    }
    j.update(mesh_json(*m, s));
    j["gpu_ms"] = timing.gpu_ms;
    for (const auto& [stage, ms] : timing.stages_ms) j["gpu_stages_ms"][stage] = ms;
  } else if (run == "mc-cpu-skin") {
    auto m = marching_cubes_cpu(*body, {LayerSelection::skin_only()});
    j.update(mesh_json(*m, since(t0)));
  } else if (run == "greedy-all") {
    auto m = mesh_voxels(*body, {VoxelMethod::Greedy, LayerSelection::all_labels()});
    j.update(mesh_json(*m, since(t0)));
  } else if (run == "cubes-count") {
    const auto c = count_exposed_faces(*body, LayerSelection::all_labels());
    uint64_t total = 0;
    for (uint64_t n : c) total += n;
    j["seconds"] = since(t0);
    j["faces"] = total;
  } else if (run == "openvdb-skin") {
    j.update(openvdb_skin(*body));
  } else if (run == "export-raw" && argc == 4) {
    j.update(export_raw(*body, argv[3]));
  } else {
    std::cerr << "unknown run '" << run << "'\n";
    return 2;
  }
  j["run"] = run;
  j["body"] = spec;
  j["load_rss_bytes"] = load_rss;
  j["peak_rss_bytes"] = peak_rss_bytes();
  std::cout << j.dump() << "\n";
  return 0;
}
