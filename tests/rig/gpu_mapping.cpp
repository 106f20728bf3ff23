// The GPU mapping pass (shaders/rig_map.comp) against the CPU reference, for every method, and the
// Scanner with the rig's mapping: a posed scan shows the tissue that is really there.
#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>

#include "gpu_test_util.h"
#include "mapping_fixture.h"
#include "sonovox/ultrasound/scanner.h"

using namespace sonovox;

TEST_CASE("GPU mapping agrees with the CPU reference", "[mapping][vulkan]") {
  const MappingMode mode = GENERATE(MappingMode::Inverse, MappingMode::Sphere, MappingMode::Hull);
  const bool breath = GENERATE(false, true);
  auto& fx = test::phantom_rig();
  auto ctx = gpu::test::make_test_context();
  auto pose = load_pose_spec("arms_raised_90");
  REQUIRE(pose);
  REQUIRE(fx.posed->set_pose(*pose, {.phase = breath ? 0.5 : 0.0,
                                     .model = breath ? BreathModel::OrganMotion : BreathModel::None}));
  auto mapper = fx.posed->mapper(mode);
  REQUIRE(mapper);
  auto gpu_map = SVX_REQUIRE_OK(RigPointMapping::create(ctx, fx.posed->field()));
  SVX_REQUIRE_OK(gpu_map->set(*mapper));
  CHECK(std::string(gpu_map->name()) == std::string(mapping_mode_name(mode)));

  // Posed body samples plus points around the body (air).
  std::vector<glm::vec4> points;
  for (const auto& q : test::body_rest_samples(fx.posed->field(), 3000, 21))
    points.emplace_back(glm::vec3(mapper->forward(q)), 0.0f);
  for (int i = 0; i < 300; ++i) points.emplace_back(-400.0f + float(i) * 3.0f, 350.0f, 900.0f, 0.0f);
  auto mapped = SVX_REQUIRE_OK(gpu_map->map_points(ctx, points));
  REQUIRE(mapped.size() == points.size());

  size_t agree = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const auto cpu = mapper->map(glm::dvec3(points[i]));
    const glm::vec4 g = mapped[i];
    const bool gpu_outside = g.x <= gpu::shader::kRigMapOutside * 0.5f;
    bool same;
    if (!cpu) {
      same = gpu_outside;
    } else {
      same = !gpu_outside && glm::length(glm::dvec3(g) - *cpu) < 0.02 * test::kMapTestVoxelMm;
    }
    if (same) ++agree;
  }
  INFO(mapping_mode_name(mode) << (breath ? " + breath" : "") << ": " << agree << " of " << points.size());
  CHECK(double(agree) / double(points.size()) >= 0.995);  // float vs double at a few ambiguous points
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("GPU mapping finds the stretched side of a flexed hip or knee as the CPU reference does",
          "[mapping][vulkan]") {
  auto& fx = test::phantom_rig();
  auto ctx = gpu::test::make_test_context();
  test::set_named_pose(fx, "sitting");
  auto mapper = fx.posed->mapper(MappingMode::Inverse);
  REQUIRE(mapper);
  auto gpu_map = SVX_REQUIRE_OK(RigPointMapping::create(ctx, fx.posed->field()));
  SVX_REQUIRE_OK(gpu_map->set(*mapper));
  std::vector<glm::vec4> points;
  for (const glm::dvec3& p : test::stretched_side_points(fx.posed->field(), *mapper))
    points.emplace_back(glm::vec3(p), 0.0f);
  REQUIRE(points.size() >= 50);
  auto mapped = SVX_REQUIRE_OK(gpu_map->map_points(ctx, points));
  size_t back = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const glm::vec4 g = mapped[i];
    if (g.w > 0.0f && glm::length(mapper->forward(glm::dvec3(g)) - glm::dvec3(points[i])) <= 0.25 * test::kMapTestVoxelMm)
      ++back;
  }
  INFO(back << " of " << points.size() << " stretched points map back on the GPU");
  CHECK(double(back) / double(points.size()) >= 0.9);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("a scan through the rig's mapping in the rest pose matches the static scan", "[mapping][vulkan]") {
  auto& fx = test::phantom_rig();
  auto ctx = gpu::test::make_test_context();
  REQUIRE(fx.posed->set_pose(Pose{}, {.model = BreathModel::None}));
  auto mapper = fx.posed->mapper(MappingMode::Inverse);
  REQUIRE(mapper);
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, fx.body));
  ProbeDesc probe = probe_preset(ProbeType::Convex);
  probe.lines = 64;
  probe.image_width = probe.image_height = 160;
  const ProbePlacement at = SVX_REQUIRE_OK(
      snap_to_skin(fx.body, {.position_mm = {200.0, -60.0, 1060.0}, .beam = {-1.0, 0.0, 0.0}, .lateral = {0.0, 0.0, 1.0}}));
  auto still = SVX_REQUIRE_OK(scanner.scan(probe, at));
  auto gpu_map = SVX_REQUIRE_OK(RigPointMapping::create(ctx, fx.posed->field()));
  SVX_REQUIRE_OK(gpu_map->set(*mapper));
  scanner.set_mapping(std::shared_ptr<PointMapping>(std::move(gpu_map)));
  auto mapped = SVX_REQUIRE_OK(scanner.scan(probe, at));
  REQUIRE(mapped.labels.size() == still.labels.size());
  size_t same = 0, inside = 0;
  double diff = 0.0;
  for (size_t i = 0; i < still.labels.size(); ++i) {
    if (!still.mask[i]) continue;
    ++inside;
    same += still.labels[i] == mapped.labels[i];
    diff += std::abs(int(still.image[i]) - int(mapped.image[i]));
  }
  REQUIRE(inside > 1000);
  CHECK(double(same) / double(inside) >= 0.99);
  CHECK(diff / double(inside) <= 3.0);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}
