// RigPointMapping::record_grid (shaders/rig_map_grid.comp): a lattice of points mapped by exact inversion
// at the nodes and interpolation between agreeing nodes gives the same rest points as the exact
// per-point pass (record), inside and outside the body, and refuses malformed lattices; the Scanner's
// posed scans (which map their fan as a lattice) show the same tissue either way.
#include <string>

#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>

#include "gpu_test_util.h"
#include "mapping_fixture.h"
#include "sonovox/session/scan_session.h"
#include "sonovox/ultrasound/scanner.h"

using namespace sonovox;

namespace {

// A coronal lattice (x fixed) over the posed body's trunk and shoulders: nx x ny points, `pixel_mm` apart.
std::vector<glm::vec4> coronal_lattice(const RestMapper& mapper, uint32_t nx, uint32_t ny, double pixel_mm) {
  const IndexBox box = mapper.field().owners().active_bbox();
  const glm::dvec3 c = mapper.field().owners().index_to_world(glm::dvec3(box.min + box.max) * 0.5);
  const glm::dvec3 top = mapper.field().owners().index_to_world(glm::dvec3(box.max));
  std::vector<glm::vec4> pts;
  for (uint32_t j = 0; j < ny; ++j)
    for (uint32_t i = 0; i < nx; ++i)
      pts.emplace_back(float(c.x), float(c.y + (double(i) - 0.5 * nx) * pixel_mm),
                       float(top.z - 150.0 - double(j) * pixel_mm), 0.0f);
  return pts;
}

bool outside(const glm::vec4& g) { return g.x <= gpu::shader::kRigMapOutside * 0.5f; }

// The phantom in `pose_name` (organ-motion breathing at `breath_phase` when > 0) and its inverse mapper.
RestMapper pose_phantom(const std::string& pose_name, double breath_phase) {
  auto& fx = test::phantom_rig();
  auto pose = load_pose_spec(pose_name);
  REQUIRE(pose);
  REQUIRE(fx.posed->set_pose(*pose, {.phase = breath_phase,
                                     .model = breath_phase > 0 ? BreathModel::OrganMotion : BreathModel::None}));
  auto mapper = fx.posed->mapper(MappingMode::Inverse);
  REQUIRE(mapper);
  return std::move(*mapper);
}

}  // namespace

TEST_CASE("record_grid agrees with the exact per-point inverse mapping", "[mapping][vulkan]") {
  const std::string pose_name = GENERATE("arms_raised_90", "torso_twist_30", "rest");
  auto& fx = test::phantom_rig();
  auto ctx = gpu::test::make_test_context();
  const RestMapper m = pose_phantom(pose_name, pose_name == "rest" ? 0.5 : 0.0);
  const RestMapper* mapper = &m;
  auto gpu_map = SVX_REQUIRE_OK(RigPointMapping::create(ctx, fx.posed->field()));
  SVX_REQUIRE_OK(gpu_map->set(*mapper));
  CHECK(gpu_map->grid_spacing_mm() == 2.0 * test::kMapTestVoxelMm);

  const uint32_t nx = 200, ny = 150;
  const double pixel_mm = 1.5;
  const auto pts = coronal_lattice(*mapper, nx, ny, pixel_mm);
  const uint32_t stride = uint32_t(gpu_map->grid_spacing_mm() / pixel_mm);
  const PointGrid grid{.dims = {nx, ny, 1u}, .stride = {stride, stride, 1u}};
  auto exact = SVX_REQUIRE_OK(gpu_map->map_points(ctx, pts));
  auto lattice = SVX_REQUIRE_OK(gpu_map->map_points(ctx, pts, &grid));
  REQUIRE(lattice.size() == exact.size());

  // Same inside/outside decision; inside, the lattice's rest point round-trips (posing it gives back the
  // sample) within the accepted 0.25 voxel and lies within 0.25 voxel of the exact one. Interpolation is
  // only taken where the middle of the cell round-trips within half that.
  const double tol = 0.25 * test::kMapTestVoxelMm;
  size_t inside = 0, round_trip = 0, near_exact = 0, same_class = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const bool out_e = outside(exact[i]), out_l = outside(lattice[i]);
    same_class += out_e == out_l;
    if (out_e || out_l) continue;
    ++inside;
    const glm::dvec3 q(lattice[i]);
    round_trip += glm::length(mapper->forward(q) - glm::dvec3(pts[i])) <= tol;
    near_exact += glm::length(q - glm::dvec3(exact[i])) <= tol;
  }
  INFO(pose_name << ": " << inside << " body points, " << round_trip << " round-trip, " << near_exact
                 << " near the exact point, " << same_class << " of " << pts.size() << " same inside/outside");
  REQUIRE(inside > pts.size() / 4);  // the lattice really covers the body
  CHECK(double(same_class) / double(pts.size()) >= 0.998);
  CHECK(double(round_trip) / double(inside) >= 0.995);
  CHECK(double(near_exact) / double(inside) >= 0.995);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("record_grid refuses malformed lattices", "[mapping][vulkan]") {
  auto& fx = test::phantom_rig();
  auto ctx = gpu::test::make_test_context();
  const RestMapper mapper = pose_phantom("rest", 0.0);
  auto gpu_map = SVX_REQUIRE_OK(RigPointMapping::create(ctx, fx.posed->field()));
  SVX_REQUIRE_OK(gpu_map->set(mapper));
  const std::vector<glm::vec4> pts(12, glm::vec4(0.0f));
  const PointGrid wrong_count{.dims = {5u, 2u, 1u}, .stride = {2u, 2u, 1u}};
  auto r = gpu_map->map_points(ctx, pts, &wrong_count);
  REQUIRE_FALSE(r);
  CHECK(r.error().message.find("grid has 10 points") != std::string::npos);
  const PointGrid zero_stride{.dims = {6u, 2u, 1u}, .stride = {0u, 2u, 1u}};
  r = gpu_map->map_points(ctx, pts, &zero_stride);
  REQUIRE_FALSE(r);
  CHECK(r.error().message.find("strides must be >= 1") != std::string::npos);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("a posed scan through the lattice mapping shows what the exact per-point mapping shows",
          "[mapping][vulkan]") {
  auto& fx = test::phantom_rig();
  auto ctx = gpu::test::make_test_context();
  const RestMapper m = pose_phantom("arms_raised_90", 0.5);
  const RestMapper* mapper = &m;
  ProbeDesc probe = probe_preset(ProbeType::Convex);
  probe.lines = 64;
  probe.image_width = probe.image_height = 160;
  const ProbePlacement at = SVX_REQUIRE_OK(snap_to_posed_skin(
      *mapper, fx.body, {.position_mm = {200.0, -60.0, 1060.0}, .beam = {-1.0, 0.0, 0.0}, .lateral = {0.0, 0.0, 1.0}}));
  UltrasoundFrame frames[2];
  for (int lattice = 0; lattice < 2; ++lattice) {
    auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, fx.body));
    auto gpu_map = SVX_REQUIRE_OK(RigPointMapping::create(ctx, fx.posed->field()));
    SVX_REQUIRE_OK(gpu_map->set(*mapper));
    if (!lattice) gpu_map->set_grid_spacing_mm(0.0);  // every sample exactly
    CHECK((gpu_map->grid_spacing_mm() > 0.0) == bool(lattice));
    scanner.set_mapping(std::shared_ptr<PointMapping>(std::move(gpu_map)));
    frames[lattice] = SVX_REQUIRE_OK(scanner.scan(probe, at));
  }
  const UltrasoundFrame &exact = frames[0], &grid = frames[1];
  REQUIRE(grid.labels.size() == exact.labels.size());
  size_t same = 0, inside = 0;
  for (size_t i = 0; i < exact.labels.size(); ++i) {
    if (!exact.mask[i]) continue;
    ++inside;
    same += exact.labels[i] == grid.labels[i];
  }
  INFO(same << " of " << inside << " fan pixels show the same tissue");
  REQUIRE(inside > 1000);
  CHECK(double(same) / double(inside) >= 0.995);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}
