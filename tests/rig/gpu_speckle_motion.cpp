// Speckle under breathing and posing (issue 23): the probe held still while the phantom breathes (phase
// 0.30 -> 0.31 and 0.50 -> 0.51) or the chest joint bends by 1 degree; every sample is mapped back to the rest
// pose by the rig's inverse mapping, so the organs' speckle moves with them. Inside liver, kidney and
// spleen the median over 5 mm tiles (a speckle-tracking kernel; 2048^2 pixels, <= 1/4 of the axial speckle)
// of the NCC after the best local sub-pixel shift is >= 0.85. (With the presets' shorter pulse, 7 mm tiles at
// 1024^2 left the kidney 6 tiles, mostly on its edge: 0.836.)
#include <catch2/catch_test_macros.hpp>

#include "gpu_test_util.h"
#include "mapping_fixture.h"
#include "sonovox/ultrasound/scanner.h"
#include "speckle_test_util.h"

using namespace sonovox;
using namespace sonovox::test;

namespace {

struct View {
  const char* name;
  ProbePlacement at;
  std::vector<uint8_t> organs;
};

// The scan of `view` with the body in `pose` at breath `phase` (organ motion), through the GPU mapping.
UltrasoundFrame posed_scan(gpu::Context& ctx, PhantomRig& fx, Scanner& scanner, const ProbeDesc& probe,
                           const ProbePlacement& at, const Pose& pose, double phase) {
  REQUIRE(fx.posed->set_pose(pose, {.phase = phase, .model = BreathModel::OrganMotion}));
  auto mapper = fx.posed->mapper(MappingMode::Inverse);
  REQUIRE(mapper);
  auto map = SVX_REQUIRE_OK(RigPointMapping::create(ctx, fx.posed->field()));
  SVX_REQUIRE_OK(map->set(*mapper));
  scanner.set_mapping(std::shared_ptr<PointMapping>(std::move(map)));
  return SVX_REQUIRE_OK(scanner.scan(probe, at));
}

}  // namespace

TEST_CASE("breathing and a 1 degree joint step keep the organs' speckle: local NCC after alignment >= 0.85 in liver, kidney and spleen", "[mapping][vulkan]") {
  auto& fx = phantom_rig();
  auto ctx = gpu::test::make_test_context();
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, fx.body));
  ProbeDesc probe = probe_preset(ProbeType::Convex);
  probe.depth_mm = 180;
  probe.image_width = probe.image_height = 2048;  // 0.09 mm pixels: <= 1/4 of the axial speckle (0.34 mm)
  const View views[] = {
      {"liver view", {.position_mm = {250, -70.013, 1150.021}, .beam = {-1, 0, 0}, .lateral = {0, 0, 1}}, {108, 88}},
      {"spleen view", {.position_mm = {-100.017, 250, 1140.009}, .beam = {0.3, -1, 0.2}, .lateral = {0, 0, 1}}, {188}},
  };
    Pose bent;  // the chest joint bent by 1 degree about its x axis
  bent.rotations["chest"] = quat_from_euler_deg({1.0, 0.0, 0.0});
  for (const View& view : views) {
    const ProbePlacement at = SVX_REQUIRE_OK(snap_to_skin(fx.body, view.at));
    struct Step { const char* what; Pose pose0, pose1; double phase0, phase1; };
    const Step steps[] = {{"breath 0.30 -> 0.31", Pose{}, Pose{}, 0.30, 0.31},
                          {"breath 0.50 -> 0.51", Pose{}, Pose{}, 0.50, 0.51},
                          {"chest 0 -> 1 deg", Pose{}, bent, 0.30, 0.30}};
    for (const Step& step : steps) {
      const UltrasoundFrame a = posed_scan(ctx, fx, scanner, probe, at, step.pose0, step.phase0);
      const UltrasoundFrame b = posed_scan(ctx, fx, scanner, probe, at, step.pose1, step.phase1);
      const std::vector<double> amp_a = amplitude(a, probe), amp_b = amplitude(b, probe);
      for (const uint8_t organ : view.organs) {
        std::vector<uint8_t> mask(a.labels.size(), 0);
        for (size_t i = 0; i < mask.size(); ++i) mask[i] = a.labels[i] == organ && a.mask[i];
        size_t tiles = 0;
        const double local = median_local_ncc(amp_a, amp_b, a.width, a.height, mask, 56, 24, &tiles);  // 5 mm tiles, +-2 mm
        INFO(view.name << ", " << step.what << ", label " << int(organ) << ": median local NCC " << local << " over "
                       << tiles << " tiles");
        CHECK(tiles >= 2);
        CHECK(local >= 0.85);
      }
    }
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}
