// Batch dataset throughput: the per-frame work of `sonovox batch` (scan 256 lines into a 512x512 image with
// labels, write the image and label PNGs atomically on a second thread while the next frame scans) timed
// over R runs of K frames; JSON on stdout with the median frames/s, and for comparison the same with the
// writes in line (serial) and the scans alone. Placements cycle through five views on the skin.
//   bench_batch [--frames K] [--runs R] [--lines N] [--image W,H] [--out DIR]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <future>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sonovox/gpu/gpu.h"
#include "sonovox/ultrasound/frame_io.h"
#include "sonovox/ultrasound/scanner.h"
#include "sonovox/volume/body.h"
#include "sonovox/median.h"

using namespace sonovox;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  int frames = 20, runs = 3;
  uint32_t lines = 256, width = 512, height = 512;
  std::string out = (std::filesystem::temp_directory_path() / "sonovox_bench_batch").string();
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--frames") frames = std::max(1, std::atoi(v.c_str()));
    else if (k == "--runs") runs = std::max(1, std::atoi(v.c_str()));
    else if (k == "--lines") lines = uint32_t(std::max(1, std::atoi(v.c_str())));
    else if (k == "--image") std::sscanf(v.c_str(), "%u,%u", &width, &height);
    else if (k == "--out") out = v;
    else { std::cerr << "unknown option " << k << "\n"; return 2; }
  }
  auto body = load_body("phantom");
  if (!body) { std::cerr << body.error().message << "\n"; return 1; }
  auto ctx = gpu::Context::create();
  if (!ctx) { std::cerr << ctx.error().message << "\n"; return 1; }
  auto scanner = Scanner::create(*ctx, *body);
  if (!scanner) { std::cerr << scanner.error().message << "\n"; return 1; }
  // Abdomen (liver), flank (kidney), bladder, chest (phased), thigh (linear): scripts/demo's views and kin.
  struct View { ProbeType type; double depth; ProbePlacement at; };
  const View views[] = {
      {ProbeType::Convex, 180, {{250, -70, 1150}, {-1, 0, 0}, {0, 0, 1}}},
      {ProbeType::Convex, 160, {{0, -400, 1100}, {0, 1, 0}, {0, 0, 1}}},
      {ProbeType::Convex, 140, {{250, 0, 926}, {-1, 0, 0}, {0, 1, 0}}},
      {ProbeType::Phased, 150, {{250, 30, 1280}, {-1, 0, 0}, {0, 1, 0}}},
      {ProbeType::Linear, 50, {{250, -90, 650}, {-1, 0, 0}, {0, 0, 1}}},
  };
  std::vector<ProbePlacement> placed;
  for (const View& v : views) {
    auto s = snap_to_skin(*body, v.at);
    if (!s) { std::cerr << s.error().message << "\n"; return 1; }
    placed.push_back(*s);
  }
  std::filesystem::create_directories(out);
  auto frame_at = [&](int i, ProbeDesc& p) -> const ProbePlacement& {
    const View& v = views[i % 5];
    p = probe_preset(v.type);
    p.depth_mm = v.depth;
    p.lines = lines;
    p.image_width = width;
    p.image_height = height;
    p.seed = uint32_t(i + 1);
    return placed[i % 5];
  };
  // Warm-up (buffer allocation for each shape).
  for (int i = 0; i < 5; ++i) {
    ProbeDesc p;
    const ProbePlacement& at = frame_at(i, p);
    if (auto f = scanner->scan(p, at, {.read_envelope = false}); !f) { std::cerr << f.error().message << "\n"; return 1; }
  }
  std::vector<double> batch_fps, serial_fps, scan_fps, gpu_ms;
  for (int r = 0; r < runs; ++r) {
    auto t0 = Clock::now();
    for (int i = 0; i < frames; ++i) {
      ProbeDesc p;
      const ProbePlacement& at = frame_at(i, p);
      auto f = scanner->scan(p, at, {.read_envelope = false});
      if (!f) { std::cerr << f.error().message << "\n"; return 1; }
      gpu_ms.push_back(f->total_gpu_ms());
      const std::string stem = out + "/" + std::to_string(i);
      if (Status st = write_frame(*f, {.image = stem + ".png", .labels = stem + "_labels.png"}); !st) {
        std::cerr << st.error().message << "\n";
        return 1;
      }
    }
    serial_fps.push_back(frames / std::chrono::duration<double>(Clock::now() - t0).count());
    // As `sonovox batch` does it: frame i's files are written on a second thread while frame i+1 scans.
    t0 = Clock::now();
    std::future<Status> pending;
    for (int i = 0; i < frames; ++i) {
      ProbeDesc p;
      const ProbePlacement& at = frame_at(i, p);
      auto f = scanner->scan(p, at, {.read_envelope = false});
      if (!f) { std::cerr << f.error().message << "\n"; return 1; }
      if (pending.valid() && !pending.get()) return 1;
      const std::string stem = out + "/p" + std::to_string(i);
      pending = std::async(std::launch::async, [fr = std::move(*f), stem]() {
        return write_frame(fr, {.image = stem + ".png", .labels = stem + "_labels.png"});
      });
    }
    if (pending.valid() && !pending.get()) return 1;
    batch_fps.push_back(frames / std::chrono::duration<double>(Clock::now() - t0).count());
    t0 = Clock::now();
    for (int i = 0; i < frames; ++i) {
      ProbeDesc p;
      const ProbePlacement& at = frame_at(i, p);
      if (auto f = scanner->scan(p, at, {.read_envelope = false}); !f) return 1;
    }
    scan_fps.push_back(frames / std::chrono::duration<double>(Clock::now() - t0).count());
  }
  std::filesystem::remove_all(out);
  nlohmann::json j = {{"device", ctx->info().name}, {"frames_per_run", frames}, {"runs", runs}, {"lines", lines},
                      {"image", {width, height}}, {"batch_frames_per_s_median", median(batch_fps)},
                      {"batch_frames_per_s", batch_fps},
                      {"serial_write_frames_per_s_median", median(serial_fps)}, {"scan_only_frames_per_s_median", median(scan_fps)},
                      {"gpu_ms_per_frame_median", median(gpu_ms)}, {"frames_per_hour", 3600 * median(batch_fps)}};
  std::cout << j.dump(2) << "\n";
  return 0;
}
