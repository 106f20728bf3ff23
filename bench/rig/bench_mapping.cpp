// bench_mapping: accuracy and speed of the posed -> rest mapping (sphere, hull, inverse).
//
// Accuracy: the ground truth pushes every rest-pose voxel (2 x 2 x 2 sub-voxel points) through the forward
// deformation into a posed grid (splat, nearest point per posed voxel; holes inside the posed body filled
// from their nearest written neighbours), then
// slice label images through the posed body are compared pixel by pixel, inside the posed body, with the
// labels each method samples. Speed: GPU milliseconds (timestamps) of the mapping pass for a 512 x 512
// slice of points, median of --runs.
//
//   bench_mapping [--body phantom:2|DIR|FILE.vdb] [--rig phantom|RIG.gltf] [--runs N (0: no timing)]
//                 [--slices N] [--spacing-mm MM (record_grid node spacing)] [--json]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include "sonovox/gpu/gpu.h"
#include "sonovox/rig/mapping.h"
#include "sonovox/rig/posed_body.h"
#include "sonovox/volume/body.h"

using namespace sonovox;

namespace {

struct Options {
  std::string body = "phantom:2";
  std::string rig = "phantom";
  int runs = 15;
  int slices = 5;  // per axis
  double spacing_mm = -1.0;  // record_grid node spacing (mm); < 0: the mapping's default
  bool json = false;
};

struct Case {
  std::string name;
  std::string pose;
  double breath_phase;
};

// The posed ground truth: a dense grid over the posed body's box.
struct PosedGrid {
  glm::ivec3 lo{0}, dims{0};
  double voxel = 1.0;
  glm::dvec3 origin{0.0};  // world of index (0,0,0) of the body grid (shared lattice)
  std::vector<uint8_t> label;
  size_t at(const glm::ivec3& i) const {
    return size_t(i.x - lo.x) + size_t(dims.x) * (size_t(i.y - lo.y) + size_t(dims.y) * size_t(i.z - lo.z));
  }
  bool in(const glm::ivec3& i) const {
    return glm::all(glm::greaterThanEqual(i, lo)) && glm::all(glm::lessThan(i, lo + dims));
  }
};

PosedGrid splat(const LabelVolume& body, const RestMapper& mapper) {
  const IndexBox box = body.active_bbox();
  const double vox = body.voxel_mm();
  const glm::dvec3 origin = body.origin_mm();
  // Each rest voxel is pushed as 2 x 2 x 2 sub-voxel points; a posed voxel takes the label of the point that
  // lands nearest its centre (a plain one-point splat quantises twice — rest lattice, posed lattice — and
  // disagrees with any exact sampling along every tissue boundary of a pose that is not lattice-aligned).
  struct Hit {
    glm::ivec3 index;
    float dist;
    uint8_t label;
  };
  std::vector<std::vector<Hit>> per_z(size_t(box.dims().z));
  tbb::parallel_for(box.min.z, box.max.z + 1, [&](int k) {
    auto& out = per_z[size_t(k - box.min.z)];
    for (int j = box.min.y; j <= box.max.y; ++j)
      for (int i = box.min.x; i <= box.max.x; ++i) {
        const uint8_t l = body.label_at({i, j, k});
        if (!l) continue;
        for (int sub = 0; sub < 8; ++sub) {
          const glm::dvec3 off((sub & 1) ? 0.25 : -0.25, (sub & 2) ? 0.25 : -0.25, (sub & 4) ? 0.25 : -0.25);
          const glm::dvec3 p = mapper.forward(body.index_to_world(glm::dvec3(i, j, k) + off));
          const glm::dvec3 f = (p - origin) / vox;
          const glm::ivec3 idx(glm::floor(f + 0.5));
          out.push_back({idx, float(glm::length(f - glm::dvec3(idx))), l});
        }
      }
  });
  glm::ivec3 lo(1 << 30), hi(-(1 << 30));
  for (auto& v : per_z)
    for (auto& h : v) {
      lo = glm::min(lo, h.index);
      hi = glm::max(hi, h.index);
    }
  PosedGrid g;
  g.lo = lo - 2;
  g.dims = hi - lo + 5;
  g.voxel = vox;
  g.origin = origin;
  g.label.assign(size_t(g.dims.x) * g.dims.y * g.dims.z, 0);
  std::vector<float> best(g.label.size(), 1e30f);
  for (auto& v : per_z)
    for (auto& h : v) {
      const size_t at = g.at(h.index);
      if (h.dist < best[at]) {
        best[at] = h.dist;
        g.label[at] = h.label;
      }
    }
  // Holes: an unwritten voxel with written neighbours on most sides takes its nearest written neighbour's
  // label (face neighbours first, then edges, then corners). Two passes close the cracks a stretch opens.
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<uint8_t> next = g.label;
    tbb::parallel_for(g.lo.z + 1, g.lo.z + g.dims.z - 1, [&](int k) {
      for (int j = g.lo.y + 1; j < g.lo.y + g.dims.y - 1; ++j)
        for (int i = g.lo.x + 1; i < g.lo.x + g.dims.x - 1; ++i) {
          const glm::ivec3 c(i, j, k);
          if (g.label[g.at(c)]) continue;
          int written = 0, best_d = 4;
          uint8_t best = 0;
          for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                const uint8_t l = g.label[g.at(c + glm::ivec3(dx, dy, dz))];
                if (!l) continue;
                ++written;
                const int d = std::abs(dx) + std::abs(dy) + std::abs(dz);
                if (d < best_d) {
                  best_d = d;
                  best = l;
                }
              }
          if (written >= 14) next[g.at(c)] = best;
        }
    });
    g.label.swap(next);
  }
  return g;
}

// Slice planes through the posed grid's lattice: `n` per axis over the central 80 % of its box.
struct Plane {
  int axis;   // 0 x (sagittal... normal x), 1 y, 2 z
  int index;  // lattice index along the axis
};

std::vector<Plane> planes_of(const PosedGrid& g, int n) {
  std::vector<Plane> out;
  for (int a = 0; a < 3; ++a)
    for (int s = 0; s < n; ++s) {
      const double f = 0.1 + 0.8 * (n == 1 ? 0.5 : double(s) / double(n - 1));
      out.push_back({a, g.lo[a] + int(f * double(g.dims[a] - 1))});
    }
  return out;
}

struct Agreement {
  uint64_t inside = 0, same = 0;
  double percent() const { return inside ? 100.0 * double(same) / double(inside) : 0.0; }
};

// Labels sampled through the GPU mapping at every lattice point of each plane, compared inside the posed
// body. grid_stride > 0: the plane goes through record_grid as a lattice with that node stride.
Result<Agreement> compare(gpu::Context& ctx, RigPointMapping& gpu_map, const LabelVolume& body, const PosedGrid& g,
                          const std::vector<Plane>& planes, uint32_t grid_stride = 0) {
  Agreement a;
  for (const Plane& pl : planes) {
    const int u = (pl.axis + 1) % 3, v = (pl.axis + 2) % 3;
    std::vector<glm::vec4> pts;
    std::vector<uint8_t> truth;
    for (int jv = g.lo[v]; jv < g.lo[v] + g.dims[v]; ++jv)
      for (int ju = g.lo[u]; ju < g.lo[u] + g.dims[u]; ++ju) {
        glm::ivec3 idx(0);
        idx[pl.axis] = pl.index;
        idx[u] = ju;
        idx[v] = jv;
        truth.push_back(g.label[g.at(idx)]);  // 0: outside the posed body, not compared
        pts.emplace_back(glm::vec3(g.origin + g.voxel * glm::dvec3(idx)), 0.0f);
      }
    const PointGrid lattice{.dims = {uint32_t(g.dims[u]), uint32_t(g.dims[v]), 1u},
                            .stride = {grid_stride, grid_stride, 1u}};
    auto mapped = gpu_map.map_points(ctx, pts, grid_stride > 0 ? &lattice : nullptr);
    if (!mapped) return mapped.error();
    for (size_t i = 0; i < pts.size(); ++i) {
      if (!truth[i]) continue;
      ++a.inside;
      a.same += body.label_at_world(glm::dvec3((*mapped)[i])) == truth[i];
    }
  }
  return a;
}

// GPU ms of the mapping pass over a 512 x 512 coronal slice through the body's centre (median of runs),
// `width_mm` wide (0: the whole body), point by point (grid false: record) or as a lattice (record_grid,
// node stride from the mapping's grid_spacing_mm()).
struct SliceTime {
  double ms = 0.0;
  double pixel_mm = 0.0;
  uint32_t stride = 1;
};
Result<SliceTime> time_slice(gpu::Context& ctx, RigPointMapping& gpu_map, const LabelVolume& body, int runs,
                             double width_mm, bool grid) {
  const IndexBox box = body.active_bbox();
  const glm::dvec3 c = body.index_to_world(glm::dvec3(box.min + box.max) * 0.5);
  const glm::dvec3 size = glm::dvec3(box.dims()) * body.voxel_mm();
  const double px = (width_mm > 0 ? width_mm : std::max(size.y, size.z)) / 512.0;
  SliceTime out{.pixel_mm = px};
  if (grid) out.stride = std::max(1u, uint32_t(std::lround(gpu_map.grid_spacing_mm() / px)));
  const uint32_t grid_stride = grid ? out.stride : 0;
  std::vector<glm::vec4> pts;
  pts.reserve(512 * 512);
  for (int r = 0; r < 512; ++r)
    for (int q = 0; q < 512; ++q)
      pts.emplace_back(float(c.x), float(c.y + (q - 255.5) * px), float(c.z + (255.5 - r) * px), 0.0f);
  const PointGrid lattice{.dims = {512u, 512u, 1u}, .stride = {grid_stride, grid_stride, 1u}};
  const VkDeviceSize bytes = pts.size() * sizeof(glm::vec4);
  auto buf = gpu::Buffer::create(ctx, {.size = bytes, .debug_name = "bench points"});
  if (!buf) return buf.error();
  auto timer = gpu::TimestampPool::create(ctx, 1);
  if (!timer) return timer.error();
  std::vector<double> ms;
  for (int i = 0; i < runs; ++i) {
    if (Status st = gpu::upload(ctx, *buf, pts.data(), bytes); !st) return st.error();
    Status st = ctx.submit_and_wait([&](VkCommandBuffer cmd) -> Status {
      timer->reset(cmd);
      const uint32_t s = timer->begin(cmd, "map");
      Status rs = grid_stride > 0 ? gpu_map.record_grid(ctx, cmd, *buf, lattice)
                                  : gpu_map.record(ctx, cmd, *buf, uint32_t(pts.size()));
      if (!rs) return rs;
      timer->end(cmd, s);
      return ok_status();
    });
    if (!st) return st.error();
    auto t = timer->read();
    if (!t) return t.error();
    ms.push_back(t->at(0).ms);
  }
  std::sort(ms.begin(), ms.end());
  out.ms = ms[ms.size() / 2];
  return out;
}

int run(const Options& o) {
  auto body = load_body(o.body);
  if (!body) return std::fprintf(stderr, "bench_mapping: %s\n", body.error().message.c_str()), 1;
  auto rig = load_rig_spec(o.rig);
  if (!rig) return std::fprintf(stderr, "bench_mapping: %s\n", rig.error().message.c_str()), 1;
  const auto t0 = std::chrono::steady_clock::now();
  auto posed = PosedBody::create(*body, std::move(*rig));
  if (!posed) return std::fprintf(stderr, "bench_mapping: %s\n", posed.error().message.c_str()), 1;
  const double field_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto ctx = gpu::Context::create();
  if (!ctx) return std::fprintf(stderr, "bench_mapping: %s\n", ctx.error().message.c_str()), 1;
  nlohmann::json out;
  const auto t1 = std::chrono::steady_clock::now();
  auto gpu_map = RigPointMapping::create(*ctx, posed->field());
  if (!gpu_map) return std::fprintf(stderr, "bench_mapping: %s\n", gpu_map.error().message.c_str()), 1;
  out["gpu_mapping_create_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  if (!o.json)
    std::printf("ownership field %.2f s, GPU mapping pipelines %.2f s\n", field_s,
                out["gpu_mapping_create_s"].get<double>());
  if (o.spacing_mm >= 0) (*gpu_map)->set_grid_spacing_mm(o.spacing_mm);

  const std::vector<Case> cases = {{"arms_raised_90", "arms_raised_90", 0.0}, {"arm_forward", "arm_forward", 0.0},
                                   {"knee_bent_60", "knee_bent_60", 0.0},     {"sitting", "sitting", 0.0},
                                   {"torso_twist_30", "torso_twist_30", 0.0}, {"full_breath", "rest", 0.5}};
  out["body"] = o.body;
  out["rig"] = o.rig;
  out["device"] = ctx->info().name;
  out["ownership_field_s"] = field_s;
  for (const Case& c : cases) {
    auto pose = load_pose_spec(c.pose);
    if (!pose) return std::fprintf(stderr, "bench_mapping: %s\n", pose.error().message.c_str()), 1;
    const BreathState breath{.phase = c.breath_phase,
                             .model = c.breath_phase > 0 ? BreathModel::OrganMotion : BreathModel::None};
    if (Status st = posed->set_pose(*pose, breath); !st)
      return std::fprintf(stderr, "bench_mapping: %s\n", st.error().message.c_str()), 1;
    auto inverse = posed->mapper(MappingMode::Inverse);
    if (!inverse) return std::fprintf(stderr, "bench_mapping: %s\n", inverse.error().message.c_str()), 1;
    const PosedGrid truth = splat(*body, *inverse);
    const auto planes = planes_of(truth, o.slices);
    nlohmann::json row;
    for (MappingMode m : {MappingMode::Sphere, MappingMode::Hull, MappingMode::Inverse}) {
      auto mapper = posed->mapper(m);
      if (!mapper) return std::fprintf(stderr, "bench_mapping: %s\n", mapper.error().message.c_str()), 1;
      if (Status st = (*gpu_map)->set(*mapper); !st)
        return std::fprintf(stderr, "bench_mapping: %s\n", st.error().message.c_str()), 1;
      auto agree = compare(*ctx, **gpu_map, *body, truth, planes);
      if (!agree) return std::fprintf(stderr, "bench_mapping: %s\n", agree.error().message.c_str()), 1;
      row[std::string(mapping_mode_name(m))] = {{"agreement_percent", agree->percent()}, {"pixels", agree->inside}};
      auto print = [&](const char* method, const Agreement& ag) {
        if (o.json) return;
        std::printf("%-15s %-12s agreement %6.2f %% of %llu pixels\n", c.name.c_str(), method, ag.percent(),
                    static_cast<unsigned long long>(ag.inside));
        std::fflush(stdout);
      };
      print(std::string(mapping_mode_name(m)).c_str(), *agree);
      if (m != MappingMode::Inverse) continue;
      // The lattice path (record_grid) at the node spacing the mapping asks for.
      const uint32_t stride = std::max(1u, uint32_t(std::lround((*gpu_map)->grid_spacing_mm() / truth.voxel)));
      auto agree_grid = compare(*ctx, **gpu_map, *body, truth, planes, stride);
      if (!agree_grid) return std::fprintf(stderr, "bench_mapping: %s\n", agree_grid.error().message.c_str()), 1;
      row["inverse_grid"] = {{"agreement_percent", agree_grid->percent()}, {"pixels", agree_grid->inside},
                             {"stride", stride}};
      print("inverse_grid", *agree_grid);
      if (o.runs > 0) {
        for (double width : {0.0, 192.0}) {  // the whole body; a probe-sized field through the trunk
          const std::string key = width > 0 ? "trunk_192mm" : "whole_body";
          auto exact = time_slice(*ctx, **gpu_map, *body, o.runs, width, false);
          if (!exact) return std::fprintf(stderr, "bench_mapping: %s\n", exact.error().message.c_str()), 1;
          auto lattice = time_slice(*ctx, **gpu_map, *body, o.runs, width, true);
          if (!lattice) return std::fprintf(stderr, "bench_mapping: %s\n", lattice.error().message.c_str()), 1;
          row["timing_512x512"][key] = {{"pixel_mm", exact->pixel_mm},
                                        {"inverse_gpu_ms", exact->ms},
                                        {"inverse_grid_gpu_ms", lattice->ms},
                                        {"grid_stride", lattice->stride}};
          if (!o.json)
            std::printf("%-15s 512x512 %-11s (%.2f mm px) GPU ms, median of %d: inverse %.2f, inverse_grid "
                        "(stride %u) %.2f\n",
                        c.name.c_str(), key.c_str(), exact->pixel_mm, o.runs, exact->ms, lattice->stride,
                        lattice->ms);
        }
      }
    }
    out["cases"][c.name] = row;
  }
  if (o.json) std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_mapping: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--body") o.body = next();
    else if (a == "--rig") o.rig = next();
    else if (a == "--spacing-mm") o.spacing_mm = std::stod(next());
    else if (a == "--runs") o.runs = std::max(0, std::stoi(next()));  // 0: accuracy only
    else if (a == "--slices") o.slices = std::max(1, std::stoi(next()));
    else if (a == "--json") o.json = true;
    else {
      std::fprintf(stderr, "usage: bench_mapping [--body SPEC] [--rig SPEC] [--runs N] [--slices N] [--spacing-mm MM] [--json]\n");
      return 2;
    }
  }
  return run(o);
}
