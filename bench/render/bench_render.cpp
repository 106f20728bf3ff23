// Headless frame time of the 3D view (engine/render) as JSON on stdout:
//   bench_render [--body SPEC] [--frames N] [--size W,H] [--skin-triangles N] [--opacity A] [--samples 1|4] [--no-scan]
// Each frame: one 256-line ultrasound scan (the probe sliding 0.5 mm per frame), the B-mode image set as
// the plane's texture, then the 3D view rendered offscreen and read back. Medians after 3 warm-up frames.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sonovox/render/body_scene.h"
#include "sonovox/render/renderer.h"
#include "sonovox/ultrasound/scanner.h"
#include "sonovox/volume/body.h"
#include "sonovox/median.h"

using namespace sonovox;

int main(int argc, char** argv) {
  std::string spec = "phantom";
  int frames = 20, w = 1280, h = 720;
  size_t skin_triangles = 0;
  float opacity = 1.0f;
  bool scan = true;
  int samples = 4;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--body") spec = next();
    else if (a == "--frames") frames = std::atoi(next().c_str());
    else if (a == "--size") { const std::string s = next(); w = std::atoi(s.c_str()); h = std::atoi(s.substr(s.find(',') + 1).c_str()); }
    else if (a == "--skin-triangles") skin_triangles = size_t(std::atol(next().c_str()));
    else if (a == "--opacity") opacity = float(std::atof(next().c_str()));
    else if (a == "--no-scan") scan = false;
    else if (a == "--samples") samples = std::atoi(next().c_str());
    else { std::cerr << "unknown option " << a << "\n"; return 2; }
  }
  auto body = load_body(spec);
  if (!body) { std::cerr << body.error().message << "\n"; return 1; }
  auto ctx = gpu::Context::create({.validation = false});
  if (!ctx) { std::cerr << ctx.error().message << "\n"; return 1; }
  const auto t0 = std::chrono::steady_clock::now();
  auto meshes = render::BodyScene::create(*ctx, *body, {.tissues = opacity < 1.0f, .skin_triangle_budget = skin_triangles});
  if (!meshes) { std::cerr << meshes.error().message << "\n"; return 1; }
  const double mesh_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto renderer = render::Renderer::create(*ctx, {.samples = VkSampleCountFlagBits(samples)});
  auto target = render::OffscreenTarget::create(*ctx, *renderer, uint32_t(w), uint32_t(h));
  auto scanner = Scanner::create(*ctx, *body);
  if (!renderer || !target || !scanner) { std::cerr << "setup failed\n"; return 1; }
  ProbeDesc probe = probe_preset(ProbeType::Convex);
  probe.lines = 256;
  (void)renderer->set_probe_shape(probe);
  const glm::dvec3 lo = meshes->bbox_min_mm(), hi = meshes->bbox_max_mm();
  render::Camera cam = render::frame_box(lo, hi, double(w) / h);
  render::Scene scene;
  meshes->fill(scene);
  scene.skin_opacity = opacity;
  std::vector<double> frame_ms, scan_ms, render_ms, render_gpu_ms;
  for (int f = 0; f < frames + 3; ++f) {
    const auto a = std::chrono::steady_clock::now();
    if (scan) {
      ProbePlacement at{.position_mm = {hi.x + 20, 0.5 * (lo.y + hi.y) - 40 + 0.5 * f, lo.z + 0.62 * (hi.z - lo.z)},
                        .beam = {-1, 0, 0}, .lateral = {0, 1, 0}};
      if (auto s = snap_to_skin(*body, at)) at = *s;
      auto fr = scanner->scan(probe, at, {.read_envelope = false});
      if (!fr) { std::cerr << fr.error().message << "\n"; return 1; }
      (void)renderer->set_image(render::ImageSlot::BMode, render::bmode_rgba(*fr));
      scene.probe = fr->frame;
      scene.fan = fr->fan;
    }
    const auto b = std::chrono::steady_clock::now();
    double gpu = 0;
    auto img = target->render_timed(*ctx, *renderer, scene, cam, &gpu);
    if (!img) { std::cerr << img.error().message << "\n"; return 1; }
    const auto c = std::chrono::steady_clock::now();
    if (f < 3) continue;
    scan_ms.push_back(std::chrono::duration<double, std::milli>(b - a).count());
    render_ms.push_back(std::chrono::duration<double, std::milli>(c - b).count());
    frame_ms.push_back(std::chrono::duration<double, std::milli>(c - a).count());
    render_gpu_ms.push_back(gpu);
  }
  nlohmann::json j;
  j["body"] = spec;
  j["device"] = ctx->info().name;
  j["size"] = {w, h};
  j["samples"] = int(renderer->samples());
  j["skin_triangles"] = meshes->skin().triangle_count();
  j["full_skin_triangles"] = meshes->full_skin_triangles();
  j["mesh_seconds"] = mesh_s;
  j["frames"] = frames;
  j["median_frame_ms"] = median(frame_ms);
  j["fps"] = 1000.0 / std::max(median(frame_ms), 1e-9);
  j["median_scan_ms"] = median(scan_ms);
  j["median_render_ms"] = median(render_ms);
  j["median_render_gpu_ms"] = median(render_gpu_ms);
  std::cout << j.dump(2) << "\n";
  return 0;
}
