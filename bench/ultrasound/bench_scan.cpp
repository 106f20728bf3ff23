// Frames per second of the ultrasound pass on the built-in phantom (2 mm), as JSON on stdout:
//   bench_scan [--frames N] [--lines L] [--samples S] [--image W] [--polish-steps N]
// Modes, measured in the same run, alternating frame by frame so machine load hits both alike:
//   static   rest-pose body, identity mapping (the product's path today)
//   mapped   a per-sample GPU mapping pass (TranslationMapping, breathing-like motion): a cheap mapping
//   posed    the phantom posed (arms_raised_90) and breathing (4 s period at 30 fps, organ motion), every
//            sample mapped back to the rest pose by the rig's inverse mapping (RigPointMapping), the mapper
//            rebuilt each frame for the new breath phase
// Each frame moves the probe a little (a trainee sweeping) and reads the image back; the envelope is
// not read back. Wall time per frame = scan() call (upload of parameters, submit, wait, readback).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sonovox/ultrasound/scanner.h"
#include "sonovox/rig/posed_body.h"
#include "sonovox/session/scan_session.h"
#include "sonovox/volume/phantom.h"
#include "sonovox/median.h"

using namespace sonovox;

int main(int argc, char** argv) {
  int frames = 30;
  ProbeDesc probe = probe_preset(ProbeType::Convex);
  probe.lines = 256;
  probe.samples = 1024;
  int polish_steps = -1;  // < 0: InverseOptions' default
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const int v = std::atoi(argv[i + 1]);
    if (a == "--frames") frames = v;
    else if (a == "--lines") probe.lines = uint32_t(v);
    else if (a == "--samples") probe.samples = uint32_t(v);
    else if (a == "--image") probe.image_width = probe.image_height = uint32_t(v);
    else if (a == "--polish-steps") polish_steps = v;  // the inverse mapping's InverseOptions::polish_steps
    else { std::cerr << "unknown option " << a << "\n"; return 2; }
  }
  auto body = make_phantom({.voxel_mm = 2.0});
  if (!body) { std::cerr << body.error().message << "\n"; return 1; }
  auto ctx = gpu::Context::create({.validation = false});
  if (!ctx) { std::cerr << ctx.error().message << "\n"; return 1; }
  auto scanner = Scanner::create(*ctx, *body);
  if (!scanner) { std::cerr << scanner.error().message << "\n"; return 1; }
  auto moved = TranslationMapping::create(*ctx);
  if (!moved) { std::cerr << moved.error().message << "\n"; return 1; }
  std::shared_ptr<TranslationMapping> mapping = std::move(*moved);
  auto identity = std::make_shared<IdentityMapping>();
  int mode_count = 2;
  auto rig = load_rig_spec("phantom");
  if (!rig) { std::cerr << rig.error().message << "\n"; return 1; }
  PosedBodyOptions posed_options;
  if (polish_steps >= 0) posed_options.inverse.polish_steps = polish_steps;
  auto posed = PosedBody::create(*body, std::move(*rig), posed_options);
  if (!posed) { std::cerr << posed.error().message << "\n"; return 1; }
  auto pose = load_pose_spec("arms_raised_90");
  if (!pose) { std::cerr << pose.error().message << "\n"; return 1; }
  // The posed mode drives the body as every host does, through a ScanSession (its own scanner).
  auto session = ScanSession::create(*ctx, *body, std::move(*posed), MappingMode::Inverse);
  if (!session) { std::cerr << session.error().message << "\n"; return 1; }
  mode_count = 3;

  const ProbePlacement base{.position_mm = {118, -70, 1150}, .beam = {-1, 0, 0}, .lateral = {0, 0, 1}};
  struct Mode { std::string name; std::vector<double> wall_ms; std::map<std::string, std::vector<double>> stage_ms; };
  Mode modes[3] = {{"static", {}, {}}, {"mapped", {}, {}}, {"posed", {}, {}}};
  for (int f = -3; f < frames; ++f) {  // 3 warm-up frames
    for (int m = 0; m < mode_count; ++m) {
      ProbePlacement at = base;
      at.position_mm.z += 0.2 * f;  // sweeping
      const auto t0 = std::chrono::steady_clock::now();
      if (m == 2) {
        if (Status st = session->set_pose(*pose, {.phase = f / 120.0, .model = BreathModel::OrganMotion}); !st) {
          std::cerr << st.error().message << "\n";
          return 1;
        }
      } else if (m == 1) {
        mapping->offset_mm = {0.0, 0.0, 8.0 * std::sin(2 * 3.14159265 * f / 60.0)};  // 2 s breath at 30 fps
        scanner->set_mapping(mapping);
      } else {
        scanner->set_mapping(identity);
      }
      auto frame = m == 2 ? session->scan(probe, at, {.read_envelope = false})
                          : scanner->scan(probe, at, {.read_envelope = false});
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (!frame) { std::cerr << frame.error().message << "\n"; return 1; }
      if (f < 0) continue;
      modes[m].wall_ms.push_back(ms);
      for (const StageTime& s : frame->stages) modes[m].stage_ms[s.stage].push_back(s.gpu_ms);
    }
  }
  nlohmann::json j;
  j["device"] = ctx->info().name;
  j["lines"] = probe.lines;
  j["samples"] = probe.samples;
  j["image"] = {probe.image_width, probe.image_height};
  j["elevation_samples"] = probe.elevation_samples;
  j["frames"] = frames;
  for (int mi = 0; mi < mode_count; ++mi) {
    const Mode& m = modes[mi];
    const double wall = median(m.wall_ms);
    nlohmann::json stages = nlohmann::json::object();
    double gpu = 0;
    for (const auto& [name, v] : m.stage_ms) {
      stages[name] = median(v);
      gpu += median(v);
    }
    j[m.name] = {{"median_frame_ms", wall}, {"fps", 1000.0 / wall}, {"median_gpu_ms", stages}, {"sum_gpu_ms", gpu}};
  }
  std::cout << j.dump(2) << "\n";
  return 0;
}
