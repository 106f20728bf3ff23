// Soak: N simulate calls on the phantom with random probe placements, poses and breath phases through the
// rig's GPU mapping, checking what a trainer running for hours needs — no NaN/Inf in any envelope sample,
// no Vulkan validation message, resident memory after warm-up growing < 1 %, a stable open-fd count and
// stable live Vulkan object counts (vk_census.cpp counts every create/destroy). Prints one JSON object;
// exits 1 when a check fails.
//
//   soak [--calls N=10000] [--warmup W=min(500, N/5)] [--seed S=1] [--voxel-mm V=3] [--mapping inverse|sphere|hull]
//        [--lines L=96] [--samples M=384] [--image P=192] [--no-validation] [--no-rss-check]
// --no-rss-check: the sanitizer build (ASan's quarantine keeps freed memory resident; LeakSanitizer checks
// leaks there instead, at exit).
#include <dirent.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sonovox/gpu/gpu.h"
#include "sonovox/rig/mapping.h"
#include "sonovox/session/scan_session.h"
#include "sonovox/rig/posed_body.h"
#include "sonovox/ultrasound/scanner.h"
#include "sonovox/volume/phantom.h"
#include "vk_census.h"

using namespace sonovox;

namespace {

uint64_t rss_bytes() {
  std::ifstream f("/proc/self/statm");
  uint64_t size = 0, resident = 0;
  f >> size >> resident;
  return resident * uint64_t(sysconf(_SC_PAGESIZE));
}

int open_fds() {
  int n = 0;
  if (DIR* d = opendir("/proc/self/fd")) {
    while (dirent* e = readdir(d)) n += e->d_name[0] != '.';
    closedir(d);
  }
  return n - 1;  // the DIR itself
}

nlohmann::json vk_counts(bool created) {
  nlohmann::json j = nlohmann::json::object();
  for (int k = 0; k < int(soak::VkKind::Count); ++k) {
    const auto kind = soak::VkKind(k);
    j[soak::vk_kind_name(kind)] = created ? soak::vk_created(kind) : soak::vk_live(kind);
  }
  return j;
}

[[noreturn]] void die(const std::string& what, const Error& e) {
  std::fprintf(stderr, "soak: %s: %s\n", what.c_str(), e.message.c_str());
  std::exit(2);
}

struct Region {
  const char* name;
  ProbeType probe;
  glm::dvec3 at_lo, at_hi;  // face start (outside the body), uniform in the box
  glm::dvec3 beam, lateral;
};

// Skin regions of the phantom (frame: +x anterior, +y left, +z up, soles at z = 0).
const Region kRegions[] = {
    {"abdomen", ProbeType::Convex, {320, -90, 980}, {320, 90, 1150}, {-1, 0, 0}, {0, 0, 1}},
    {"chest", ProbeType::Phased, {320, -110, 1250}, {320, 60, 1380}, {-1, 0, 0}, {0, 1, 0}},
    {"flank_left", ProbeType::Convex, {-40, 360, 1000}, {60, 360, 1200}, {0, -1, 0}, {0, 0, 1}},
    {"flank_right", ProbeType::Convex, {-40, -360, 1000}, {60, -360, 1200}, {0, 1, 0}, {0, 0, 1}},
    {"neck", ProbeType::Linear, {260, -30, 1480}, {260, 30, 1540}, {-1, 0, 0}, {0, 1, 0}},
    {"thigh", ProbeType::Linear, {260, -140, 500}, {260, 140, 800}, {-1, 0, 0}, {0, 0, 1}},
};

}  // namespace

int main(int argc, char** argv) {
  int calls = 10000, warmup = -1;
  uint32_t seed = 1;
  double voxel_mm = 3.0;
  std::string mapping_name = "inverse";
  uint32_t lines = 96, samples = 384, image = 192;
  bool validation = true;
  bool rss_check = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto val = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "soak: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--calls") calls = std::stoi(val());
    else if (a == "--warmup") warmup = std::stoi(val());
    else if (a == "--seed") seed = uint32_t(std::stoul(val()));
    else if (a == "--voxel-mm") voxel_mm = std::stod(val());
    else if (a == "--mapping") mapping_name = val();
    else if (a == "--lines") lines = uint32_t(std::stoul(val()));
    else if (a == "--samples") samples = uint32_t(std::stoul(val()));
    else if (a == "--image") image = uint32_t(std::stoul(val()));
    else if (a == "--no-validation") validation = false;
    else if (a == "--no-rss-check") rss_check = false;
    else {
      std::fprintf(stderr, "usage: soak [--calls N] [--warmup W] [--seed S] [--voxel-mm V] [--mapping M] "
                           "[--lines L] [--samples M] [--image P] [--no-validation] [--no-rss-check]\n");
      return 2;
    }
  }
  if (calls < 2) calls = 2;
  if (warmup < 0) warmup = std::min(500, calls / 5);
  warmup = std::clamp(warmup, 1, calls - 1);
  auto mode = parse_mapping_mode(mapping_name);
  if (!mode) die("--mapping", mode.error());

  const auto t_setup = std::chrono::steady_clock::now();
  gpu::ContextDesc cd;
  cd.app_name = "sonovox-soak";
  cd.validation = validation;
  auto ctx = gpu::Context::create(cd);
  if (!ctx) die("gpu::Context::create", ctx.error());
  auto body = make_phantom({voxel_mm});
  if (!body) die("make_phantom", body.error());
  auto rig = load_rig_spec("phantom");
  if (!rig) die("load_rig_spec(phantom)", rig.error());
  auto posed = PosedBody::create(*body, std::move(*rig));
  if (!posed) die("PosedBody::create", posed.error());
  auto session = ScanSession::create(*ctx, *body, std::move(*posed), *mode);
  if (!session) die("ScanSession::create", session.error());
  const std::vector<std::string> pose_names = {"rest", "arms_raised_90", "arm_forward", "knee_bent_60", "sitting",
                                               "torso_twist_30"};
  std::vector<Pose> poses;
  for (const auto& n : pose_names) {
    auto p = load_pose_spec(n);
    if (!p) die("load_pose_spec(" + n + ")", p.error());
    poses.push_back(std::move(*p));
  }
  const double setup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_setup).count();

  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  uint64_t bad_samples = 0, frames = 0, snap_misses = 0, errors = 0;
  std::string first_error;
  uint64_t rss_warm = 0, rss_peak = 0, rss_end = 0;
  int fd_warm = 0;
  nlohmann::json vk_warm;
  double scan_ms_sum = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  auto t_warm = t0;
  for (int call = 0; call < calls; ++call) {
    const Region& reg = kRegions[rng() % std::size(kRegions)];
    const Pose& pose = poses[rng() % poses.size()];
    BreathState breath{u01(rng), (rng() % 4) ? BreathModel::OrganMotion : BreathModel::BoneScale};
    ProbeDesc probe = probe_preset(reg.probe);
    probe.lines = lines;
    probe.samples = samples;
    probe.image_width = probe.image_height = image;
    probe.seed = uint32_t(rng());
    probe.gain_db = -10 + 20 * u01(rng);
    ProbePlacement at;
    at.position_mm = reg.at_lo + (reg.at_hi - reg.at_lo) * glm::dvec3(u01(rng), u01(rng), u01(rng));
    const double tilt = (u01(rng) - 0.5) * 0.5;  // about +-14 degrees
    at.beam = glm::normalize(reg.beam + tilt * reg.lateral);
    at.lateral = reg.lateral;

    const Status st = session->set_pose(pose, breath);
    Result<ProbePlacement> snapped = st ? session->snap_to_skin(at, 600.0) : Result<ProbePlacement>(st.error());
    if (!snapped && snapped.error().code == ErrorCode::NotFound) {
      ++snap_misses;  // a legitimate answer (no skin along that line in this pose): scan where it was
      snapped = at;
    }
    if (!snapped) {
      if (errors++ == 0) first_error = snapped.error().message;
    } else {
      auto frame = session->scan(probe, *snapped);
      if (!frame) {
        if (errors++ == 0) first_error = frame.error().message;
      } else {
        ++frames;
        for (float v : frame->envelope) bad_samples += !std::isfinite(v);
        if (frame->image.size() != size_t(image) * image) ++errors;
        scan_ms_sum += frame->total_gpu_ms();
      }
    }
    if (call == warmup - 1) {
      rss_warm = rss_bytes();
      fd_warm = open_fds();
      vk_warm = vk_counts(false);
      t_warm = std::chrono::steady_clock::now();
    }
    if (call >= warmup) rss_peak = std::max(rss_peak, rss_bytes());
  }
  const auto t1 = std::chrono::steady_clock::now();
  rss_end = rss_bytes();
  const int fd_end = open_fds();
  const nlohmann::json vk_end = vk_counts(false);
  const size_t validation_messages = ctx->validation_message_count();

  const double growth_pct = 100.0 * (double(rss_end) - double(rss_warm)) / double(rss_warm);
  const bool vk_stable = vk_end == vk_warm;
  nlohmann::json out;
  out["calls"] = calls;
  out["warmup_calls"] = warmup;
  out["seed"] = seed;
  out["body"] = "phantom:" + std::to_string(voxel_mm);
  out["mapping"] = mapping_name;
  out["probe"] = {{"lines", lines}, {"samples", samples}, {"image", image}};
  out["device"] = ctx->info().name;
  out["validation"] = ctx->validation_enabled();
  out["setup_seconds"] = setup_s;
  out["seconds"] = std::chrono::duration<double>(t1 - t0).count();
  out["calls_per_second"] = double(calls) / std::chrono::duration<double>(t1 - t0).count();
  out["mean_gpu_ms"] = frames ? scan_ms_sum / double(frames) : 0.0;
  out["frames"] = frames;
  out["snap_misses"] = snap_misses;
  out["errors"] = errors;
  if (!first_error.empty()) out["first_error"] = first_error;
  out["nonfinite_envelope_samples"] = bad_samples;
  out["validation_messages"] = validation_messages;
  out["rss_after_warmup_bytes"] = rss_warm;
  out["rss_end_bytes"] = rss_end;
  out["rss_peak_after_warmup_bytes"] = rss_peak;
  out["rss_growth_percent"] = growth_pct;
  out["open_fds_after_warmup"] = fd_warm;
  out["open_fds_end"] = fd_end;
  out["vk_live_after_warmup"] = vk_warm;
  out["vk_live_end"] = vk_end;
  out["vk_created_total"] = vk_counts(true);
  nlohmann::json checks;
  checks["finite_envelope"] = bad_samples == 0;
  checks["no_errors"] = errors == 0;
  checks["no_validation_messages"] = validation_messages == 0;
  if (rss_check) checks["rss_growth_below_1_percent"] = growth_pct < 1.0;
  checks["fds_stable"] = fd_end == fd_warm;
  checks["vk_objects_stable"] = vk_stable;
  bool pass = true;
  for (auto& [k, v] : checks.items()) pass = pass && v.get<bool>();
  out["checks"] = checks;
  out["pass"] = pass;
  std::printf("%s\n", out.dump(2).c_str());
  if (validation_messages) std::fprintf(stderr, "%s\n", ctx->validation_report().c_str());
  return pass ? 0 : 1;
}
