// bench_mapping: accuracy and speed of the posed -> rest mapping (sphere, hull, inverse).
//
// Accuracy: the ground truth pushes every rest-pose voxel (N x N x N sub-voxel points, --splat N, default 2),
// and the air voxels touching the body (as air, moved with a neighbouring body voxel's bone weights),
// through the forward deformation into a posed grid (splat, nearest point per posed voxel; holes inside the
// posed body filled from their nearest written neighbours; folds — posed voxels reached from rest points
// more than 3 voxels apart — keep the nearest label of each of two sheets), then
// slice label images through the posed body are compared pixel by pixel, inside the posed body, with the
// labels each method samples. Speed: GPU milliseconds (timestamps) of the mapping pass for a 512 x 512
// slice of points, median of --runs.
//
//   bench_mapping [--body phantom:2|DIR|FILE.vdb] [--rig phantom|RIG.gltf] [--runs N (0: no timing)]
//                 [--slices N] [--spacing-mm MM (record_grid node spacing)] [--splat N] [--no-air-shell]
//                 [--case NAME] [--json]
// SVX_DIAG=1 in the environment adds diagnostics of the differing pixels (stderr samples, stdout counts).
#include <algorithm>
#include <atomic>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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
#include "rig/rig_map_internal.h"

using namespace sonovox;

namespace {

struct Options {
  std::string body = "phantom:2";
  std::string rig = "phantom";
  int runs = 15;
  int slices = 5;  // per axis
  double spacing_mm = -1.0;  // record_grid node spacing (mm); < 0: the mapping's default
  std::string only;  // --case NAME: that case only
  InverseOptions inverse;  // --candidates, --iterations, --newton, --polish
  int splat = 2;  // ground truth: splat x splat x splat points per rest voxel
  bool air_shell = true;  // --no-air-shell: splat the body's voxels only (the truth before 2026-12-14 08:40)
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
  // Folds: where rest points far apart (> kFoldVoxels) land in one posed voxel, the deformation is not
  // one-to-one and each sheet's tissue is really there. `sheets[i]`: the labels of the nearest point of
  // each of two sheets (the first sheet seen, the points far from it), 0 where a voxel has one sheet.
  std::vector<std::array<uint8_t, 2>> sheets;
  size_t at(const glm::ivec3& i) const {
    return size_t(i.x - lo.x) + size_t(dims.x) * (size_t(i.y - lo.y) + size_t(dims.y) * size_t(i.z - lo.z));
  }
  bool in(const glm::ivec3& i) const {
    return glm::all(glm::greaterThanEqual(i, lo)) && glm::all(glm::lessThan(i, lo + dims));
  }
};

constexpr int kFoldVoxels = 3;

// The owner joint of a neighbour (of 26) in the body when rest voxel i is air beside the body, else -1.
int shell_owner(const LabelVolume& body, const RestMapper& mapper, const glm::ivec3& i) {
  if (body.label_at(i)) return -1;
  // face neighbours first (the voxel the air touches most), then edges, then corners
  for (int ring = 1; ring <= 3; ++ring)
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (std::abs(dx) + std::abs(dy) + std::abs(dz) != ring) continue;
          const glm::ivec3 n = i + glm::ivec3(dx, dy, dz);
          if (!body.label_at(n)) continue;
          const int o = mapper.field().owner_at_world(body.index_to_world(glm::dvec3(n)));
          if (o >= 0) return o;
        }
  return -1;
}

PosedGrid splat(const LabelVolume& body, const RestMapper& mapper, int sub, bool air_shell) {
  const IndexBox box = body.active_bbox();
  const double vox = body.voxel_mm();
  const glm::dvec3 origin = body.origin_mm();
  auto posed_index = [&](const glm::dvec3& rest_index, glm::dvec3* frac) {
    const glm::dvec3 f = (mapper.forward(body.index_to_world(rest_index)) - origin) / vox;
    if (frac) *frac = f;
    return glm::ivec3(glm::floor(f + 0.5));
  };
  // Pass 1: the posed box, from the voxel centres (sub-voxel points land within a stretched voxel of them).
  std::vector<std::pair<glm::ivec3, glm::ivec3>> slab_box(size_t(box.dims().z), {glm::ivec3(1 << 30), glm::ivec3(-(1 << 30))});
  tbb::parallel_for(box.min.z, box.max.z + 1, [&](int k) {
    auto& [lo, hi] = slab_box[size_t(k - box.min.z)];
    for (int j = box.min.y; j <= box.max.y; ++j)
      for (int i = box.min.x; i <= box.max.x; ++i) {
        if (!body.label_at({i, j, k})) continue;
        const glm::ivec3 idx = posed_index(glm::dvec3(i, j, k), nullptr);
        lo = glm::min(lo, idx);
        hi = glm::max(hi, idx);
      }
  });
  glm::ivec3 lo(1 << 30), hi(-(1 << 30));
  for (const auto& [l, h] : slab_box) {
    lo = glm::min(lo, l);
    hi = glm::max(hi, h);
  }
  PosedGrid g;
  g.lo = lo - 4;
  g.dims = hi - lo + 9;
  g.voxel = vox;
  g.origin = origin;
  const size_t n = size_t(g.dims.x) * g.dims.y * g.dims.z;
  // Pass 2: each rest voxel as sub^3 sub-voxel points; a posed voxel takes the label of the point that
  // lands nearest its centre (a plain one-point splat quantises twice — rest lattice, posed lattice — and
  // disagrees with any exact sampling along every tissue boundary of a pose that is not lattice-aligned;
  // denser points bring the truth closer to the label at the exact preimage). A point only reaches posed
  // voxel centres within its sub-cell's circumradius (sqrt(3)/2 of the point spacing): without that cap
  // the outermost points, a half spacing inside the surface, would claim the posed voxels up to half a
  // voxel beyond it, and the truth's body would be fatter than the deformed body by about a quarter voxel
  // (counted against every method, since only the truth's body is compared). Holes the cap leaves in
  // stretched regions are filled below. Per voxel and sheet, the nearest point is an atomic minimum of
  // (distance bits << 8 | label); the first point's rest voxel (packed) defines sheet 0.
  const double reach = 0.5 * std::sqrt(3.0) / double(sub) + 1e-6;
  std::vector<std::atomic<uint64_t>> nearest(2 * n);
  std::vector<std::atomic<int64_t>> first(n);
  for (auto& a : nearest) a.store(~0ull, std::memory_order_relaxed);
  for (auto& a : first) a.store(-1, std::memory_order_relaxed);
  const glm::ivec3 rd = box.dims();
  const int shell = air_shell ? 1 : 0;
  tbb::parallel_for(box.min.z - shell, box.max.z + shell + 1, [&](int k) {
    for (int j = box.min.y - shell; j <= box.max.y + shell; ++j)
      for (int i = box.min.x - shell; i <= box.max.x + shell; ++i) {
        const uint8_t l = body.label_at({i, j, k});
        // The air voxels beside the body are splatted too (label 0): the body's surface in the truth is then
        // where a body point and an air point land equally near, not up to a reach beyond the last body
        // point (the truth's body was about 0.1 voxel fatter than the deformed body, counted against
        // every method as "reads air").
        const int air_owner = l || !air_shell ? -1 : shell_owner(body, mapper, {i, j, k});
        if (!l && air_owner < 0) continue;
        const int64_t rest_key = int64_t(i - box.min.x) + int64_t(rd.x) * (int64_t(j - box.min.y) + int64_t(rd.y) * (k - box.min.z));
        for (int sz = 0; sz < sub; ++sz)
          for (int sy = 0; sy < sub; ++sy)
            for (int sx = 0; sx < sub; ++sx) {
              const glm::dvec3 off = (glm::dvec3(sx, sy, sz) + 0.5) / double(sub) - 0.5;
              glm::dvec3 f;
              glm::ivec3 idx;
              if (l) {
                idx = posed_index(glm::dvec3(i, j, k) + off, &f);
              } else {
                // moved like the body voxel it touches (the mapping's fixed point weighs points outside
                // the body the same way)
                const glm::dvec3 q = body.index_to_world(glm::dvec3(i, j, k) + off);
                f = (rig_map_internal::forward_as_owner(mapper.field(), mapper.deformation(), air_owner, q) - origin) / vox;
                idx = glm::ivec3(glm::floor(f + 0.5));
              }
              const double dist = glm::length(f - glm::dvec3(idx));
              if (dist > reach || !g.in(idx)) continue;
              const size_t at = g.at(idx);
              const float dist_f = float(dist);
              uint32_t bits;
              std::memcpy(&bits, &dist_f, 4);
              if (!l) {  // air: competes for the nearest point of sheet 0, defines no sheet
                auto& slot = nearest[2 * at];
                uint64_t cur = slot.load(std::memory_order_relaxed);
                const uint64_t key = uint64_t(bits) << 8;
                while (key < cur && !slot.compare_exchange_weak(cur, key, std::memory_order_relaxed)) {
                }
                continue;
              }
              int64_t expected = -1;
              first[at].compare_exchange_strong(expected, rest_key, std::memory_order_relaxed);
              const int64_t ref = expected < 0 ? rest_key : expected;
              const glm::ivec3 r0(int(ref % rd.x), int((ref / rd.x) % rd.y), int(ref / (int64_t(rd.x) * rd.y)));
              const glm::ivec3 d = glm::abs(glm::ivec3(i, j, k) - box.min - r0);
              const int sheet = std::max({d.x, d.y, d.z}) > kFoldVoxels ? 1 : 0;
              const uint64_t key = (uint64_t(bits) << 8) | l;
              auto& slot = nearest[2 * at + size_t(sheet)];
              uint64_t cur = slot.load(std::memory_order_relaxed);
              while (key < cur && !slot.compare_exchange_weak(cur, key, std::memory_order_relaxed)) {
              }
            }
      }
  });
  g.label.assign(n, 0);
  g.sheets.assign(n, {0, 0});
  std::vector<uint8_t> reached(n, 0);  // a body or an air point reached the voxel (not a hole)
  for (size_t at = 0; at < n; ++at) {
    const uint64_t a = nearest[2 * at].load(), b = nearest[2 * at + 1].load();
    const uint64_t m = std::min(a, b);
    reached[at] = m != ~0ull;
    if (m != ~0ull) g.label[at] = uint8_t(m & 0xff);
    if (a != ~0ull && b != ~0ull && (a & 0xff) && (b & 0xff)) g.sheets[at] = {uint8_t(a & 0xff), uint8_t(b & 0xff)};
  }
  // Holes: an unwritten voxel with written neighbours on most sides takes its nearest written neighbour's
  // label (face neighbours first, then edges, then corners). Two passes close the cracks a stretch opens.
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<uint8_t> next = g.label;
    tbb::parallel_for(g.lo.z + 1, g.lo.z + g.dims.z - 1, [&](int k) {
      for (int j = g.lo.y + 1; j < g.lo.y + g.dims.y - 1; ++j)
        for (int i = g.lo.x + 1; i < g.lo.x + g.dims.x - 1; ++i) {
          const glm::ivec3 c(i, j, k);
          if (g.label[g.at(c)] || reached[g.at(c)]) continue;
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
  uint64_t folded = 0;         // compared pixels in a fold (two sheets landed there)
  uint64_t folded_differ = 0;  // of those, the pixels whose label differs from the nearest point's
  uint64_t fold_tolerant = 0;  // same, or in a fold with either sheet's label
  // Of the differing pixels: the mapping found no rest point (reads air); it found one whose forward image
  // misses the pixel by more than 0.25 voxel; it found an exact one (a preimage with another label).
  uint64_t differ_air = 0, differ_inexact = 0, differ_exact = 0;
  // Of the air ones: the truth's voxel has a 6-neighbour outside the truth's body (the skin's last voxel,
  // where the truth's and the mapping's surfaces differ by a fraction of a voxel).
  uint64_t differ_air_surface = 0;
  // SVX_DIAG only: of the air ones, those the CPU reference maps, and maps to the truth's label; the exact
  // ones outside folds and ties, those within 0.05 voxel of p, and those the CPU reference gets right.
  uint64_t diag_cpu_found = 0, diag_cpu_right = 0;
  uint64_t diag_other = 0, diag_other_tight = 0, diag_other_cpu_right = 0;
  // Of the exact ones: the rest point lies on a face between two rest voxels (within kTieVoxels), and the
  // voxel across that face has the truth's label. Nearest-voxel sampling is a tie there: 90-degree turns
  // about a joint that sits on a face of the lattice send posed voxel centres exactly onto rest faces, and
  // which side the sampler or the splat's nearest point falls on is float rounding.
  uint64_t differ_tie = 0;
  double percent() const { return inside ? 100.0 * double(same) / double(inside) : 0.0; }
  double fold_tolerant_percent() const { return inside ? 100.0 * double(fold_tolerant) / double(inside) : 0.0; }
  double tie_tolerant_percent() const { return inside ? 100.0 * double(fold_tolerant + differ_tie) / double(inside) : 0.0; }
};

constexpr double kTieVoxels = 0.01;

// The rest point q sits within kTieVoxels of a face of its nearest voxel whose other side has `label`.
bool face_tie(const LabelVolume& body, const glm::dvec3& q, uint8_t label) {
  const glm::dvec3 f = (q - body.origin_mm()) / body.voxel_mm();
  for (int a = 0; a < 3; ++a) {
    const double frac = f[a] - std::floor(f[a]);  // 0.5: on the face between two voxel centres
    if (std::abs(frac - 0.5) > kTieVoxels) continue;
    glm::dvec3 other = q;
    other[a] += (frac < 0.5 ? 1.0 : -1.0) * 2.0 * kTieVoxels * body.voxel_mm();
    if (body.label_at_world(other) == label) return true;
  }
  return false;
}

// The truth's voxel i is in its body and has a face neighbour outside it.
bool on_truth_surface(const PosedGrid& g, const glm::ivec3& i) {
  for (int a = 0; a < 3; ++a)
    for (int s : {-1, 1}) {
      glm::ivec3 n = i;
      n[a] += s;
      if (!g.in(n) || !g.label[g.at(n)]) return true;
    }
  return false;
}

// Labels sampled through the GPU mapping at every lattice point of each plane, compared inside the posed
// body. grid_stride > 0: the plane goes through record_grid as a lattice with that node stride.
Result<Agreement> compare(gpu::Context& ctx, RigPointMapping& gpu_map, const LabelVolume& body, const PosedGrid& g,
                          const std::vector<Plane>& planes, const RestMapper& forward, uint32_t grid_stride = 0) {
  Agreement a;
  for (const Plane& pl : planes) {
    const int u = (pl.axis + 1) % 3, v = (pl.axis + 2) % 3;
    std::vector<glm::vec4> pts;
    std::vector<uint8_t> truth;
    std::vector<std::array<uint8_t, 2>> sheets;
    std::vector<glm::ivec3> lattice_index;
    for (int jv = g.lo[v]; jv < g.lo[v] + g.dims[v]; ++jv)
      for (int ju = g.lo[u]; ju < g.lo[u] + g.dims[u]; ++ju) {
        glm::ivec3 idx(0);
        idx[pl.axis] = pl.index;
        idx[u] = ju;
        idx[v] = jv;
        lattice_index.push_back(idx);
        truth.push_back(g.label[g.at(idx)]);  // 0: outside the posed body, not compared
        sheets.push_back(g.sheets[g.at(idx)]);
        pts.emplace_back(glm::vec3(g.origin + g.voxel * glm::dvec3(idx)), 0.0f);
      }
    const PointGrid lattice{.dims = {uint32_t(g.dims[u]), uint32_t(g.dims[v]), 1u},
                            .stride = {grid_stride, grid_stride, 1u}};
    auto mapped = gpu_map.map_points(ctx, pts, grid_stride > 0 ? &lattice : nullptr);
    if (!mapped) return mapped.error();
    for (size_t i = 0; i < pts.size(); ++i) {
      if (!truth[i]) continue;
      ++a.inside;
      const uint8_t got = body.label_at_world(glm::dvec3((*mapped)[i]));
      const bool same = got == truth[i];
      const bool folded = sheets[i][1] != 0;
      a.same += same;
      a.folded += folded;
      a.folded_differ += folded && !same;
      a.fold_tolerant += same || (folded && (got == sheets[i][0] || got == sheets[i][1]));
      if (!same) {
        const glm::vec4 q = (*mapped)[i];
        if (q.w <= 0.0f) {
          ++a.differ_air;
          a.differ_air_surface += on_truth_surface(g, lattice_index[i]);
          if (std::getenv("SVX_DIAG")) {  // does the CPU reference (double precision, no hint) find it?
            auto cpu = forward.map(glm::dvec3(pts[i]));
            a.diag_cpu_found += cpu.has_value();
            a.diag_cpu_right += cpu && body.label_at_world(*cpu) == truth[i];
            if (a.differ_air % 50 == 1)
              std::fprintf(stderr, "air: plane %d/%d p=(%.1f,%.1f,%.1f) truth %u cpu %s\n", pl.axis, pl.index,
                           pts[i].x, pts[i].y, pts[i].z, truth[i], cpu ? "found" : "air");
          }
        } else {
          const double miss = glm::length(forward.forward(glm::dvec3(q)) - glm::dvec3(pts[i])) / g.voxel;
          (miss > 0.25 ? a.differ_inexact : a.differ_exact)++;
          const bool tie = miss <= 0.25 && !(folded && (got == sheets[i][0] || got == sheets[i][1])) &&
                           face_tie(body, glm::dvec3(q), truth[i]);
          a.differ_tie += tie;
          if (std::getenv("SVX_DIAG") && miss <= 0.25 && !tie && !folded) {
            ++a.diag_other;
            a.diag_other_tight += miss <= 0.05;
            auto cpu = forward.map(glm::dvec3(pts[i]));
            a.diag_other_cpu_right += cpu && body.label_at_world(*cpu) == truth[i];
          }
        }
      }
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
  auto posed = PosedBody::create(*body, std::move(*rig), {.inverse = o.inverse});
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
  out["splat_points_per_axis"] = o.splat;
  for (const Case& c : cases) {
    if (!o.only.empty() && c.name != o.only) continue;
    auto pose = load_pose_spec(c.pose);
    if (!pose) return std::fprintf(stderr, "bench_mapping: %s\n", pose.error().message.c_str()), 1;
    const BreathState breath{.phase = c.breath_phase,
                             .model = c.breath_phase > 0 ? BreathModel::OrganMotion : BreathModel::None};
    if (Status st = posed->set_pose(*pose, breath); !st)
      return std::fprintf(stderr, "bench_mapping: %s\n", st.error().message.c_str()), 1;
    auto inverse = posed->mapper(MappingMode::Inverse);
    if (!inverse) return std::fprintf(stderr, "bench_mapping: %s\n", inverse.error().message.c_str()), 1;
    const PosedGrid truth = splat(*body, *inverse, o.splat, o.air_shell);
    const auto planes = planes_of(truth, o.slices);
    nlohmann::json row;
    for (MappingMode m : {MappingMode::Sphere, MappingMode::Hull, MappingMode::Inverse}) {
      auto mapper = posed->mapper(m);
      if (!mapper) return std::fprintf(stderr, "bench_mapping: %s\n", mapper.error().message.c_str()), 1;
      if (Status st = (*gpu_map)->set(*mapper); !st)
        return std::fprintf(stderr, "bench_mapping: %s\n", st.error().message.c_str()), 1;
      auto agree = compare(*ctx, **gpu_map, *body, truth, planes, *inverse);
      if (!agree) return std::fprintf(stderr, "bench_mapping: %s\n", agree.error().message.c_str()), 1;
      auto agreement_json = [](const Agreement& ag) {
        return nlohmann::json{{"agreement_percent", ag.percent()},
                              {"pixels", ag.inside},
                              {"fold_pixels", ag.folded},
                              {"fold_pixels_differing", ag.folded_differ},
                              {"differing_pixels", ag.inside - ag.same},
                              {"fold_tolerant_agreement_percent", ag.fold_tolerant_percent()},
                              {"differing_air", ag.differ_air},
                              {"differing_air_on_surface", ag.differ_air_surface},
                              {"differing_inexact", ag.differ_inexact},
                              {"differing_exact", ag.differ_exact},
                              {"differing_face_ties", ag.differ_tie},
                              {"fold_and_tie_tolerant_agreement_percent", ag.tie_tolerant_percent()}};
      };
      row[std::string(mapping_mode_name(m))] = agreement_json(*agree);
      auto print = [&](const char* method, const Agreement& ag) {
        if (o.json) return;
        std::printf("%-15s %-12s agreement %6.2f %% of %llu pixels; %llu differ, %llu of them in folds (%llu fold "
                    "pixels); fold-tolerant %6.2f %%; differing: %llu air (%llu on the surface), %llu inexact, %llu exact (%llu face "
                    "ties); fold- and tie-tolerant %6.2f %%\n",
                    c.name.c_str(), method, ag.percent(), static_cast<unsigned long long>(ag.inside),
                    static_cast<unsigned long long>(ag.inside - ag.same),
                    static_cast<unsigned long long>(ag.folded_differ), static_cast<unsigned long long>(ag.folded),
                    ag.fold_tolerant_percent(), static_cast<unsigned long long>(ag.differ_air),
                    static_cast<unsigned long long>(ag.differ_air_surface),
                    static_cast<unsigned long long>(ag.differ_inexact), static_cast<unsigned long long>(ag.differ_exact),
                    static_cast<unsigned long long>(ag.differ_tie), ag.tie_tolerant_percent());
        std::fflush(stdout);
      };
      print(std::string(mapping_mode_name(m)).c_str(), *agree);
      if (std::getenv("SVX_DIAG"))
        std::printf("  diag: of the %llu air pixels the CPU inverse maps %llu, %llu of them to the truth's label\n",
                    static_cast<unsigned long long>(agree->differ_air), static_cast<unsigned long long>(agree->diag_cpu_found),
                    static_cast<unsigned long long>(agree->diag_cpu_right));
      if (std::getenv("SVX_DIAG"))
        std::printf("  diag: %llu exact differing pixels outside folds and ties, %llu of them within 0.05 voxel, the CPU "
                    "reference right for %llu\n",
                    static_cast<unsigned long long>(agree->diag_other), static_cast<unsigned long long>(agree->diag_other_tight),
                    static_cast<unsigned long long>(agree->diag_other_cpu_right));
      if (m != MappingMode::Inverse) continue;
      // The lattice path (record_grid) at the node spacing the mapping asks for.
      const uint32_t stride = std::max(1u, uint32_t(std::lround((*gpu_map)->grid_spacing_mm() / truth.voxel)));
      auto agree_grid = compare(*ctx, **gpu_map, *body, truth, planes, *inverse, stride);
      if (!agree_grid) return std::fprintf(stderr, "bench_mapping: %s\n", agree_grid.error().message.c_str()), 1;
      row["inverse_grid"] = agreement_json(*agree_grid);
      row["inverse_grid"]["stride"] = stride;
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
    else if (a == "--case") o.only = next();
    else if (a == "--candidates") o.inverse.max_candidates = std::stoi(next());
    else if (a == "--iterations") o.inverse.iterations = std::stoi(next());
    else if (a == "--newton") o.inverse.newton_steps = std::stoi(next());
    else if (a == "--polish") o.inverse.polish_steps = std::stoi(next());
    else if (a == "--no-air-shell") o.air_shell = false;
    else if (a == "--splat") o.splat = std::clamp(std::stoi(next()), 1, 6);
    else {
      std::fprintf(stderr, "usage: bench_mapping [--body SPEC] [--rig SPEC] [--runs N] [--slices N] [--spacing-mm MM] "
                           "[--splat N] [--no-air-shell] [--case NAME] [--candidates N] [--iterations N] [--newton N] "
                           "[--polish N] [--json]\n");
      return 2;
    }
  }
  return run(o);
}
