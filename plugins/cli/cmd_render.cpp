// sonovox render BODY [--rig R --pose P --breath B --breath-model M --mapping sphere|hull|inverse]
//                [--camera EYE,TARGET,UP] [--fov DEG]
//                [--probe TYPE --at X,Y,Z --beam X,Y,Z --lateral X,Y,Z [--snap-to-skin] probe options...]
//                [--plane bmode|labels|none] [--skin-opacity A] [--tissues all|none|G1,G2,...]
//                [--skin-triangles N] --size W,H --out view.png [--us-out us.png] [--json]
// The headless 3D view: the same Renderer the simulator window uses, drawn into an offscreen image. With a
// rig the display skin (and tissue layers) are skinned into the pose, the probe snaps to the posed skin and
// the fan is scanned through the rig's posed -> rest mapping (a ScanSession), as `sonovox scan` does.
#include <iostream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "probe_options.h"
#include "rig_options.h"
#include "sonovox/gpu/gpu.h"
#include "sonovox/render/body_scene.h"
#include "sonovox/render/posed_scene.h"
#include "sonovox/render/renderer.h"
#include "sonovox/ultrasound/frame_io.h"
#include "sonovox/ultrasound/scanner.h"
#include "sonovox/volume/body.h"

namespace sonovox::cli {
namespace {

constexpr const char* kUsage =
    "usage: sonovox render BODY [--rig RIG --pose POSE --breath PHASE --breath-model organ|bone|none "
    "--mapping sphere|hull|inverse] [--camera EYE,TARGET,UP] [--fov DEG] [--probe convex|linear|phased --at X,Y,Z "
    "--beam X,Y,Z --lateral X,Y,Z [--snap-to-skin] (scan's probe options)] [--plane bmode|labels|none] "
    "[--skin-opacity A] [--tissues all|none|G1,G2,...] [--skin-triangles N] --size W,H --out view.png "
    "[--us-out us.png] [--json]";

Result<render::Camera> parse_camera(const std::string& text) {
  std::stringstream ss(text);
  std::string item;
  std::vector<double> v;
  while (std::getline(ss, item, ',')) {
    auto x = parse_number("--camera", item);
    if (!x) return x.error();
    v.push_back(*x);
  }
  if (v.size() != 9) {
    return fail(ErrorCode::InvalidArgument, "--camera needs EYE,TARGET,UP as 9 comma-separated numbers, got '", text, "'");
  }
  render::Camera c;
  c.eye_mm = {v[0], v[1], v[2]};
  c.target_mm = {v[3], v[4], v[5]};
  c.up = {v[6], v[7], v[8]};
  const double dist = glm::length(c.target_mm - c.eye_mm);
  c.near_mm = std::max(1.0, dist * 0.02);
  c.far_mm = dist * 6.0 + 2000.0;
  return c;
}

// --tissues: "all", "none" or gray values; NotFound names a label the body has no mesh for.
Status apply_tissues(const std::string& text, std::vector<render::BodyLayer>& layers) {
  if (text == "all") return ok_status();
  std::set<int> want;
  if (text != "none") {
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
      auto g = parse_count("--tissues", item);
      if (!g) return g.error();
      bool found = false;
      for (const auto& l : layers) found |= l.label == *g;
      if (!found) return fail(ErrorCode::NotFound, "--tissues: the body has no tissue layer with label ", *g);
      want.insert(int(*g));
    }
  }
  for (auto& l : layers) l.visible = want.count(l.label) > 0;
  return ok_status();
}

}  // namespace

int cmd_render(int argc, char** argv) {
  std::vector<std::string> options = {"--rig", "--pose", "--breath", "--breath-model", "--mapping", "--camera", "--fov", "--plane", "--skin-opacity",
                                      "--tissues", "--skin-triangles", "--size", "--out", "--us-out"};
  for (const std::string& o : probe_option_names()) options.push_back(o);
  auto args = parse_args(argc, argv, 2, {"--snap-to-skin", "--json"}, options);
  if (!args) return report("render", args.error());
  const Args& a = *args;
  if (a.positional.size() != 1 || !a.value("--out") || !a.value("--size")) {
    return report("render", fail(ErrorCode::InvalidArgument, kUsage));
  }
  auto rig_request = parse_rig_options(a, a.positional[0]);
  if (!rig_request) return report("render", rig_request.error());
  auto size = parse_size("--size", *a.value("--size"));
  if (!size) return report("render", size.error());
  if (size->x > 8192 || size->y > 8192) {
    return report("render", fail(ErrorCode::InvalidArgument, "--size ", size->x, "x", size->y, " exceeds 8192x8192"));
  }
  render::PlaneContent plane = render::PlaneContent::BMode;
  if (const std::string* p = a.value("--plane")) {
    if (*p == "bmode") plane = render::PlaneContent::BMode;
    else if (*p == "labels") plane = render::PlaneContent::Labels;
    else if (*p == "none") plane = render::PlaneContent::None;
    else return report("render", fail(ErrorCode::InvalidArgument, "--plane must be bmode, labels or none, got '", *p, "'"));
  }
  double opacity = 1.0;
  if (const std::string* s = a.value("--skin-opacity")) {
    auto v = parse_number("--skin-opacity", *s);
    if (!v) return report("render", v.error());
    if (*v < 0 || *v > 1) return report("render", fail(ErrorCode::InvalidArgument, "--skin-opacity must be in [0, 1], got ", *v));
    opacity = *v;
  }
  uint32_t skin_triangles = 0;
  if (const std::string* s = a.value("--skin-triangles")) {
    auto v = parse_count("--skin-triangles", *s);
    if (!v) return report("render", v.error());
    skin_triangles = *v;
  }
  const bool with_probe = a.value("--at") || a.value("--beam") || a.value("--lateral");
  ProbeDesc probe;
  ProbePlacement at;
  if (with_probe) {
    auto p = probe_from_args(a);
    if (!p) return report("render", p.error());
    probe = *p;
    auto pl = placement_from_args(a);
    if (!pl) return report("render", pl.error());
    at = *pl;
  } else if (a.value("--probe") || a.has("--snap-to-skin")) {
    return report("render", fail(ErrorCode::InvalidArgument, "--probe needs --at, --beam and --lateral"));
  }
  std::optional<render::Camera> camera;
  if (const std::string* s = a.value("--camera")) {
    auto c = parse_camera(*s);
    if (!c) return report("render", c.error());
    camera = *c;
  }
  if (const std::string* s = a.value("--fov")) {
    auto v = parse_number("--fov", *s);
    if (!v) return report("render", v.error());
    if (!camera) camera = render::Camera{};
    camera->fov_y_deg = *v;
  }

  auto body = load_body_with_progress(a.positional[0]);
  if (!body) return report("render", body.error());
  auto ctx = gpu::Context::create();
  if (!ctx) return report("render", ctx.error());
  // A posed, breathing body; with a probe, the scan session owns it: the probe snaps to the posed skin and
  // the fan is scanned through the rig's mapping.
  std::optional<PosedBody> own_posed;
  if (rig_request->active()) {
    auto pb = make_posed_body(*body, *rig_request);
    if (!pb) return report("render", pb.error());
    own_posed.emplace(std::move(*pb));
  }
  std::optional<ScanSession> session;
  if (with_probe) {
    auto s = own_posed ? ScanSession::create(*ctx, *body, std::move(*own_posed), rig_request->mapping)
                       : ScanSession::create(*ctx, *body);
    if (!s) return report("render", s.error());
    session.emplace(std::move(*s));
    own_posed.reset();
    if (a.has("--snap-to-skin")) {
      auto snapped = session->snap_to_skin(at);
      if (!snapped) return report("render", snapped.error());
      at = *snapped;
    }
  }
  PosedBody* posed = session ? session->posed() : own_posed ? &*own_posed : nullptr;
  const bool want_tissues = !a.value("--tissues") || *a.value("--tissues") != "none";
  const DisplayBody* display = nullptr;  // posed: the meshes of the body cut at its contacts
  if (posed) {
    auto d = posed->display();
    if (!d) return report("render", d.error());
    display = *d;
  }
  auto scene_meshes = render::BodyScene::create(*ctx, *body, {.tissues = want_tissues && opacity < 1.0,
                                                              .skin_triangle_budget = skin_triangles,
                                                              .display = display});
  if (!scene_meshes) return report("render", scene_meshes.error());
  if (const std::string* t = a.value("--tissues"); t && opacity < 1.0) {
    if (Status st = apply_tissues(*t, scene_meshes->layers()); !st) return report("render", st.error());
  }
  std::optional<render::PosedScene> posed_scene;
  glm::dvec3 box_lo = scene_meshes->bbox_min_mm(), box_hi = scene_meshes->bbox_max_mm();
  if (posed) {
    auto ps = render::PosedScene::create(*ctx, *scene_meshes, *posed, {.tissues = !scene_meshes->layers().empty()});
    if (!ps) return report("render", ps.error());
    posed_scene.emplace(std::move(*ps));
    if (Status st = posed_scene->update(*ctx, posed->deformation()); !st) return report("render", st.error());
    if (Status st = posed_scene->posed_bounds(box_lo, box_hi); !st) return report("render", st.error());
  }
  const double aspect = double(size->x) / double(size->y);
  if (!camera) {
    camera = render::frame_box(box_lo, box_hi, aspect);
  } else if (!a.value("--camera")) {
    const double fov = camera->fov_y_deg;
    camera = render::frame_box(box_lo, box_hi, aspect);
    camera->fov_y_deg = fov;
  }
  if (Status st = render::validate(*camera); !st) return report("render", st.error());

  auto renderer = render::Renderer::create(*ctx, {});
  if (!renderer) return report("render", renderer.error());
  render::Scene scene;
  if (posed_scene) posed_scene->fill(*scene_meshes, scene);
  else scene_meshes->fill(scene);
  scene.skin_opacity = float(opacity);
  scene.plane = plane;
  std::optional<UltrasoundFrame> frame;
  if (with_probe) {
    auto f = session->scan(probe, at, {.read_envelope = false});
    if (!f) return report("render", f.error());
    frame = std::move(*f);
    if (Status st = renderer->set_probe_shape(probe); !st) return report("render", st.error());
    if (Status st = renderer->set_image(render::ImageSlot::BMode, render::bmode_rgba(*frame)); !st) {
      return report("render", st.error());
    }
    if (Status st = renderer->set_image(render::ImageSlot::Labels, render::label_rgba(*frame, body->tissues())); !st) {
      return report("render", st.error());
    }
    scene.probe = frame->frame;
    scene.fan = frame->fan;
  }
  auto target = render::OffscreenTarget::create(*ctx, *renderer, uint32_t(size->x), uint32_t(size->y));
  if (!target) return report("render", target.error());
  double gpu_ms = 0.0;
  auto image = target->render_timed(*ctx, *renderer, scene, *camera, &gpu_ms);
  if (!image) return report("render", image.error());
  if (Status st = render::write_png(*a.value("--out"), *image); !st) return report("render", st.error());
  if (const std::string* us = a.value("--us-out")) {
    if (!frame) return report("render", fail(ErrorCode::InvalidArgument, "--us-out needs a probe (--at ...)"));
    if (Status st = write_frame(*frame, {.image = *us}); !st) return report("render", st.error());
  }
  if (a.has("--json")) {
    auto v3 = [](const glm::dvec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); };
    nlohmann::json j;
    j["body"] = a.positional[0];
    j["device"] = ctx->info().name;
    j["size"] = {size->x, size->y};
    j["samples"] = int(renderer->samples());
    j["camera"] = {{"eye_mm", v3(camera->eye_mm)}, {"target_mm", v3(camera->target_mm)}, {"up", v3(camera->up)},
                   {"fov_y_deg", camera->fov_y_deg}};
    j["skin_triangles"] = scene_meshes->skin().triangle_count();
    j["full_skin_triangles"] = scene_meshes->full_skin_triangles();
    nlohmann::json layers = nlohmann::json::array();
    for (const auto& l : scene_meshes->layers()) {
      layers.push_back({{"label", l.label}, {"name", l.name}, {"visible", l.visible}, {"triangles", l.mesh.triangle_count()}});
    }
    j["tissues"] = layers;
    j["skin_opacity"] = opacity;
    if (posed) {
      j["rig"] = posed->rig().name;
      j["pose"] = posed->pose().name;
      j["breath_phase"] = posed->breath().phase;
      j["mapping"] = std::string(mapping_mode_name(rig_request->mapping));
      j["posed_bbox_mm"] = {v3(box_lo), v3(box_hi)};
    }
    j["gpu_ms"] = gpu_ms;
    if (frame) {
      j["probe"] = {{"type", to_string(probe.type)}, {"position_mm", v3(frame->frame.position_mm)},
                    {"beam", v3(frame->frame.beam)}, {"lateral", v3(frame->frame.lateral)}};
      j["ultrasound_gpu_ms"] = frame->total_gpu_ms();
    }
    j["out"] = *a.value("--out");
    std::cout << j.dump(2) << "\n";
  }
  return 0;
}

}  // namespace sonovox::cli
