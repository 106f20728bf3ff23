// Golden images of the headless 3D view on the built-in phantom (2 mm): rest pose, posed (its own rig), the
// probe with its fan; and properties of the scene.
//
// Goldens (tests/render/golden/*.png, 256 x 192) are regenerated with
//   SONOVOX_UPDATE_GOLDEN=1 build-render/tests/render/test_render "golden*"
// Tolerance: see check_golden() in render_test_util.h (mean |diff| <= 2, <= 1 % of pixels off by > 48).
// Every test runs with validation on and fails on any validation message.
#include <catch2/catch_test_macros.hpp>

#include "gpu_test_util.h"
#include "render_test_util.h"
#include "sonovox/render/body_scene.h"
#include "sonovox/render/posed_scene.h"
#include "sonovox/rig/mapping.h"
#include "sonovox/session/scan_session.h"
#include "sonovox/rig/posed_body.h"
#include "sonovox/volume/phantom.h"

using namespace sonovox;
using namespace sonovox::test;

namespace {

constexpr uint32_t kW = 256, kH = 192;

struct Fixture {
  gpu::Context ctx = gpu::test::make_test_context();
  LabelVolume body = gpu::test::require_ok(make_phantom({.voxel_mm = 2.0}), "make_phantom");
  render::Renderer renderer = gpu::test::require_ok(render::Renderer::create(ctx, {}), "Renderer::create");
  render::OffscreenTarget target =
      gpu::test::require_ok(render::OffscreenTarget::create(ctx, renderer, kW, kH), "OffscreenTarget::create");
};

// The probe on the abdomen, sagittal plane (lateral +z), looking into the body (-x); the camera on the
// body's right side so the fan faces it.
const ProbePlacement kAbdomen{.position_mm = {250, -40, 1080}, .beam = {-1, 0, 0}, .lateral = {0, 0, 1}};
const render::Camera kSideCamera{.eye_mm = {350, -800, 1150}, .target_mm = {120, -40, 1030}, .up = {0, 0, 1},
                                 .near_mm = 20, .far_mm = 5000};

size_t differing_pixels(const render::RgbImage& a, const render::RgbImage& b, int threshold) {
  size_t n = 0;
  for (size_t p = 0; p < size_t(a.width) * a.height; ++p) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int(a.rgb[3 * p + c]) - int(b.rgb[3 * p + c])));
    n += worst > threshold;
  }
  return n;
}

}  // namespace

TEST_CASE("golden: the phantom's rest pose, opaque skin, from the front", "[vulkan][golden]") {
  Fixture f;
  auto meshes = SVX_REQUIRE_OK(render::BodyScene::create(f.ctx, f.body, {.tissues = false, .skin_triangle_budget = 60'000}));
  render::Scene scene;
  meshes.fill(scene);
  const render::Camera cam = render::frame_box(meshes.bbox_min_mm(), meshes.bbox_max_mm(), double(kW) / kH);
  const render::RgbImage img = SVX_REQUIRE_OK(f.target.render(f.ctx, f.renderer, scene, cam));
  // The body is lit and in the middle; the corners are background.
  const auto px = [&](uint32_t x, uint32_t y) { return &img.rgb[3 * (size_t(y) * kW + x)]; };
  CHECK(px(kW / 2, kH / 2)[0] > 100);
  CHECK(int(px(2, 2)[0]) == int(std::lround(0.11f * 255)));
  check_golden("rest_front", img);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(f.ctx);
}

TEST_CASE("golden: a posed body (arms raised 90) with the probe on the abdomen and its fan", "[vulkan][golden][rig]") {
  Fixture f;
  PosedBody posed = SVX_REQUIRE_OK(PosedBody::create(f.body, SVX_REQUIRE_OK(load_rig_spec("phantom"))));
  // As the hosts do: the display meshes from the body cut open at its contacts.
  const DisplayBody* display = SVX_REQUIRE_OK(posed.display());
  auto meshes = SVX_REQUIRE_OK(render::BodyScene::create(
      f.ctx, f.body, {.tissues = false, .skin_triangle_budget = 60'000, .display = display}));
  const Pose arms = SVX_REQUIRE_OK(load_pose_spec("arms_raised_90"));
  SVX_REQUIRE_OK(posed.set_pose(arms));
  auto posed_scene = SVX_REQUIRE_OK(render::PosedScene::create(f.ctx, meshes, posed));
  SVX_REQUIRE_OK(posed_scene.update(f.ctx, posed.deformation()));
  glm::dvec3 lo, hi;
  SVX_REQUIRE_OK(posed_scene.posed_bounds(lo, hi));
  // No display triangle spans the armpits as the arms lift: every posed edge stays within twice the
  // longest rest edge (or 20 mm); without the cut the skin from arm to chest stretched past 100 mm.
  {
    const SurfaceMesh& rest = meshes.skin_rest().mesh;
    const std::vector<glm::vec3> now = SVX_REQUIRE_OK(posed_scene.posed_skin_positions());
    REQUIRE(now.size() == rest.positions_mm.size());
    double rest_max = 0, posed_max = 0;
    for (size_t t = 0; t + 2 < rest.indices.size(); t += 3)
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = rest.indices[t + size_t(k)], b = rest.indices[t + size_t((k + 1) % 3)];
        rest_max = std::max(rest_max, double(glm::length(rest.positions_mm[a] - rest.positions_mm[b])));
        posed_max = std::max(posed_max, double(glm::length(now[a] - now[b])));
      }
    INFO("longest edge: rest " << rest_max << " mm, posed " << posed_max << " mm");
    CHECK(posed_max <= std::max(20.0, 2.0 * rest_max));
  }
  // The arms stand out sideways: the posed skin is much wider (y) than the rest skin, no taller.
  const double rest_width = meshes.bbox_max_mm().y - meshes.bbox_min_mm().y;
  CHECK(hi.y - lo.y > 1.5 * rest_width);

  // The probe on the posed abdomen; the fan scanned through the rig's mapping.
  const RestMapper mapper = SVX_REQUIRE_OK(posed.mapper(MappingMode::Inverse));
  const ProbePlacement at = SVX_REQUIRE_OK(snap_to_posed_skin(mapper, f.body, kAbdomen));
  auto mapping = SVX_REQUIRE_OK(RigPointMapping::create(f.ctx, posed.field()));
  SVX_REQUIRE_OK(mapping->set(mapper));
  auto scanner = SVX_REQUIRE_OK(Scanner::create(f.ctx, f.body));
  scanner.set_mapping(std::shared_ptr<PointMapping>(std::move(mapping)));
  ProbeDesc probe = probe_preset(ProbeType::Convex);
  probe.lines = 128;
  probe.samples = 512;
  probe.image_width = probe.image_height = 256;
  const UltrasoundFrame frame = SVX_REQUIRE_OK(scanner.scan(probe, at, {.read_envelope = false}));
  SVX_REQUIRE_OK(f.renderer.set_probe_shape(probe));
  SVX_REQUIRE_OK(f.renderer.set_image(render::ImageSlot::BMode, render::bmode_rgba(frame)));

  render::Scene scene;
  posed_scene.fill(meshes, scene);
  scene.skin_opacity = 0.35f;
  scene.probe = frame.frame;
  scene.fan = frame.fan;
  // From the front-right, high enough to see the arms and the sagittal fan.
  render::Camera cam = render::frame_box(lo, hi, double(kW) / kH);
  const glm::dvec3 view = cam.eye_mm - cam.target_mm;
  cam.eye_mm = cam.target_mm + glm::length(view) * glm::dvec3(0.6, -0.75, 0.2);
  const render::RgbImage posed_img = SVX_REQUIRE_OK(f.target.render(f.ctx, f.renderer, scene, cam));
  check_golden("posed_arms_raised_probe", posed_img);

  // The rest pose from the same camera differs over a sizeable area (the arms moved).
  meshes.fill(scene);
  const render::RgbImage rest_img = SVX_REQUIRE_OK(f.target.render(f.ctx, f.renderer, scene, cam));
  CHECK(differing_pixels(posed_img, rest_img, 24) > kW * kH / 40);
  // The rest pose through the skinner (an identity deformation) draws what the rest mesh draws.
  SVX_REQUIRE_OK(posed.set_pose(Pose{}));
  SVX_REQUIRE_OK(posed_scene.update(f.ctx, posed.deformation()));
  posed_scene.fill(meshes, scene);
  const render::RgbImage skinned_rest = SVX_REQUIRE_OK(f.target.render(f.ctx, f.renderer, scene, cam));
  CHECK(differing_pixels(skinned_rest, rest_img, 24) < kW * kH / 500);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(f.ctx);
}

TEST_CASE("golden: the probe on the abdomen with its B-mode fan, see-through skin", "[vulkan][golden]") {
  Fixture f;
  auto meshes = SVX_REQUIRE_OK(render::BodyScene::create(f.ctx, f.body, {.tissues = false, .skin_triangle_budget = 60'000}));
  auto scanner = SVX_REQUIRE_OK(Scanner::create(f.ctx, f.body));
  ProbeDesc probe = probe_preset(ProbeType::Convex);
  probe.lines = 128;
  probe.samples = 512;
  probe.image_width = probe.image_height = 256;
  const ProbePlacement at = SVX_REQUIRE_OK(snap_to_skin(f.body, kAbdomen));
  const UltrasoundFrame frame = SVX_REQUIRE_OK(scanner.scan(probe, at, {.read_envelope = false}));
  SVX_REQUIRE_OK(f.renderer.set_probe_shape(probe));
  SVX_REQUIRE_OK(f.renderer.set_image(render::ImageSlot::BMode, render::bmode_rgba(frame)));
  SVX_REQUIRE_OK(f.renderer.set_image(render::ImageSlot::Labels, render::label_rgba(frame, f.body.tissues())));
  render::Scene scene;
  meshes.fill(scene);
  scene.skin_opacity = 0.3f;
  scene.probe = frame.frame;
  scene.fan = frame.fan;
  const render::RgbImage with_fan = SVX_REQUIRE_OK(f.target.render(f.ctx, f.renderer, scene, kSideCamera));
  check_golden("probe_abdomen_fan", with_fan);

  // The fan is really there: without the plane, or with the label slice instead, the image changes
  // over a sizeable area (the fan covers ~5 % of this view).
  scene.plane = render::PlaneContent::None;
  const render::RgbImage no_fan = SVX_REQUIRE_OK(f.target.render(f.ctx, f.renderer, scene, kSideCamera));
  CHECK(differing_pixels(with_fan, no_fan, 24) > kW * kH / 50);
  scene.plane = render::PlaneContent::Labels;
  const render::RgbImage labels = SVX_REQUIRE_OK(f.target.render(f.ctx, f.renderer, scene, kSideCamera));
  CHECK(differing_pixels(with_fan, labels, 24) > kW * kH / 50);
  // Without the probe nothing of probe or fan is drawn.
  scene.probe.reset();
  const render::RgbImage no_probe = SVX_REQUIRE_OK(f.target.render(f.ctx, f.renderer, scene, kSideCamera));
  CHECK(differing_pixels(no_fan, no_probe, 24) > 100);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(f.ctx);
}

TEST_CASE("tissue layers show through a see-through skin only, and hiding a layer removes it", "[vulkan]") {
  Fixture f;
  auto meshes = SVX_REQUIRE_OK(render::BodyScene::create(
      f.ctx, f.body, {.tissues = true, .skin_triangle_budget = 30'000, .tissue_triangle_budget = 8'000}));
  REQUIRE(!meshes.layers().empty());
  const render::Camera cam = render::frame_box(meshes.bbox_min_mm(), meshes.bbox_max_mm(), double(kW) / kH);
  render::Scene scene;
  auto render_with = [&](float opacity, bool tissues) {
    for (auto& l : meshes.layers()) l.visible = tissues;
    meshes.fill(scene);
    scene.skin_opacity = opacity;
    return SVX_REQUIRE_OK(f.target.render(f.ctx, f.renderer, scene, cam));
  };
  const auto opaque_on = render_with(1.0f, true), opaque_off = render_with(1.0f, false);
  const auto clear_on = render_with(0.3f, true), clear_off = render_with(0.3f, false);
  CHECK(differing_pixels(opaque_on, opaque_off, 0) == 0);        // an opaque skin hides every layer
  CHECK(differing_pixels(clear_on, clear_off, 16) > kW * kH / 50);  // see-through: the organs appear
  CHECK(differing_pixels(opaque_off, clear_off, 16) > kW * kH / 50);
  // With the body wall hidden (the default layer set), hiding the liver changes some pixels of the view.
  for (auto& l : meshes.layers()) l.visible = render::default_layer_visible(l.name);
  meshes.fill(scene);
  const auto organs = SVX_REQUIRE_OK(f.target.render(f.ctx, f.renderer, scene, cam));
  bool found = false;
  for (auto& l : meshes.layers()) {
    if (l.name == "Liver") {
      l.visible = false;
      found = true;
    }
  }
  REQUIRE(found);
  meshes.fill(scene);
  const auto no_liver = SVX_REQUIRE_OK(f.target.render(f.ctx, f.renderer, scene, cam));
  const size_t liver_px = differing_pixels(organs, no_liver, 16);
  CHECK(liver_px > 50);
  CHECK(liver_px < differing_pixels(organs, clear_off, 16));
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(f.ctx);
}
