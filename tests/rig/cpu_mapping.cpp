// The posed -> rest mapping on the CPU: the inverse mapping round-trips in every reference pose and at
// full breath, the seed's sphere and hull methods work in the rest pose, and bad input is refused.
#include <algorithm>

#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>

#include "mapping_fixture.h"
#include "rig/rig_map_internal.h"
#include "sonovox/session/scan_session.h"
#include "sonovox/ultrasound/probe.h"

using namespace sonovox;

namespace {

struct RoundTrip {
  size_t samples = 0, accepted = 0, within = 0;
  double fraction() const { return samples ? double(within) / double(samples) : 0.0; }
};

RoundTrip round_trip(const RestMapper& mapper, const std::vector<glm::dvec3>& rest, double tol_mm) {
  RoundTrip r;
  for (const glm::dvec3& q_true : rest) {
    const glm::dvec3 p = mapper.forward(q_true);
    ++r.samples;
    const auto q = mapper.map(p);
    if (!q) continue;
    ++r.accepted;
    if (glm::length(mapper.forward(*q) - p) <= tol_mm) ++r.within;
  }
  return r;
}

}  // namespace

TEST_CASE("mapping mode names round-trip and unknown names are refused", "[mapping]") {
  for (MappingMode m : {MappingMode::Sphere, MappingMode::Hull, MappingMode::Inverse}) {
    auto parsed = parse_mapping_mode(mapping_mode_name(m));
    REQUIRE(parsed);
    CHECK(*parsed == m);
  }
  auto bad = parse_mapping_mode("nearest");
  REQUIRE_FALSE(bad);
  CHECK(bad.error().message.find("nearest") != std::string::npos);
}

TEST_CASE("inverse mapping is the identity in the rest pose", "[mapping]") {
  auto& fx = test::phantom_rig();
  REQUIRE(fx.posed->set_pose(Pose{}, {.phase = 0.0, .model = BreathModel::None}));
  auto mapper = fx.posed->mapper(MappingMode::Inverse);
  REQUIRE(mapper);
  const auto rest = test::body_rest_samples(fx.posed->field(), 2000, 7);
  size_t same = 0;
  for (const auto& q : rest) {
    const auto m = mapper->map(q);
    if (m && glm::length(*m - q) < 1e-3) ++same;  // float weights: sums are 1 to ~1e-7
  }
  CHECK(double(same) / double(rest.size()) >= 0.999);
  // A point well outside the body maps to nothing (reads as air).
  CHECK_FALSE(mapper->map({0.0, 0.0, -500.0}).has_value());
  CHECK_FALSE(mapper->map({600.0, 0.0, 1000.0}).has_value());
}

TEST_CASE("inverse mapping round-trips within 0.25 voxel for >= 99.5 % of body samples", "[mapping]") {
  const char* pose_name = GENERATE("arms_raised_90", "arm_forward", "knee_bent_60", "sitting", "torso_twist_30",
                                   "rest+breath");
  auto& fx = test::phantom_rig();
  const bool breath = std::string(pose_name) == "rest+breath";
  auto pose = load_pose_spec(breath ? "rest" : pose_name);
  REQUIRE(pose);
  REQUIRE(fx.posed->set_pose(*pose, {.phase = breath ? 0.5 : 0.0,
                                     .model = breath ? BreathModel::OrganMotion : BreathModel::None}));
  auto mapper = fx.posed->mapper(MappingMode::Inverse);
  REQUIRE(mapper);
  const auto rest = test::body_rest_samples(fx.posed->field(), 6000, 11);
  const RoundTrip r = round_trip(*mapper, rest, 0.25 * test::kMapTestVoxelMm);
  INFO(pose_name << ": " << r.within << " of " << r.samples << " within 0.25 voxel, " << r.accepted << " accepted");
  CHECK(r.fraction() >= 0.995);
}

TEST_CASE("the stretched side of a flexed hip or knee maps back although no bone's rigid inverse lands there",
          "[mapping]") {
  auto& fx = test::phantom_rig();
  test::set_named_pose(fx, "sitting");
  auto mapper = fx.posed->mapper(MappingMode::Inverse);
  REQUIRE(mapper);
  const auto posed = test::stretched_side_points(fx.posed->field(), *mapper);
  const size_t stretched = posed.size();
  size_t back = 0;
  for (const glm::dvec3& p : posed) {
    const auto r = mapper->map(p);
    if (r && glm::length(mapper->forward(*r) - p) <= 0.25 * test::kMapTestVoxelMm) ++back;
  }
  INFO(back << " of " << stretched << " stretched voxels map back");
  REQUIRE(stretched >= 50);
  CHECK(double(back) / double(stretched) >= 0.9);
}

TEST_CASE("accepted points in the sitting pose's blend zones are polished to the convergence target", "[mapping]") {
  // The fixed point stops at a quarter-voxel residual where it converges slowly (a 90-degree hip's blend);
  // where that blend crushes tissue a quarter voxel in posed space is most of a rest voxel, so accepted
  // points get up to InverseOptions::polish_steps more Newton steps towards converge_voxels.
  auto& fx = test::phantom_rig();
  test::set_named_pose(fx, "sitting");
  const OwnershipField& field = fx.posed->field();
  std::vector<glm::dvec3> blended;
  for (const glm::dvec3& q : test::body_rest_samples(field, 20000, 23))
    if (field.weights_at(q).count >= 2) blended.push_back(q);
  REQUIRE(blended.size() >= 1000);
  // share of accepted points above the target; *near: share within 0.1 voxel of the true rest point
  auto loose_share = [&](const InverseOptions& options, size_t* accepted, double* near) {
    auto mapper = RestMapper::create(field, fx.posed->deformation(), MappingMode::Inverse, nullptr, options);
    REQUIRE(mapper);
    size_t loose = 0, n = 0;
    double err = 0.0;
    for (const glm::dvec3& q_true : blended) {
      const glm::dvec3 p = mapper->forward(q_true);
      const auto q = mapper->map(p);
      if (!q) continue;
      ++n;
      err += glm::length(*q - q_true) <= 0.1 * test::kMapTestVoxelMm;
      loose += glm::length(mapper->forward(*q) - p) > options.converge_voxels * test::kMapTestVoxelMm;
    }
    *accepted = n;
    *near = n ? err / double(n) : 0.0;
    return n ? double(loose) / double(n) : 1.0;
  };
  size_t n_on = 0, n_off = 0;
  double err_on = 0.0, err_off = 0.0;
  const double on = loose_share({}, &n_on, &err_on);
  const double off = loose_share({.polish_steps = 0}, &n_off, &err_off);
  INFO(blended.size() << " blended samples; above the target: " << 100.0 * on << " % polished ("
       << n_on << " accepted, " << 100.0 * err_on << " % within 0.1 voxel of the true rest point), " << 100.0 * off << " % without ("
       << n_off << " accepted, " << 100.0 * err_off << " %)");
  CHECK(n_on >= n_off);  // polishing never loses an accepted point
  CHECK(on <= 0.5 * off);
  CHECK(err_on > err_off);
}

TEST_CASE("a posed limb maps back to the limb's rest tissue", "[mapping]") {
  auto& fx = test::phantom_rig();
  test::set_named_pose(fx, "arms_raised_90");
  auto mapper = fx.posed->mapper(MappingMode::Inverse);
  REQUIRE(mapper);
  // Rest points of the left upper arm's voxels: after posing they sit elsewhere, and map back to where
  // they came from (the deformation is rigid away from joints).
  const Skeleton& s = fx.posed->rig().skeleton;
  const int arm = s.find("upper_arm.L");
  REQUIRE(arm >= 0);
  size_t tested = 0, back = 0;
  for (const auto& q : test::body_rest_samples(fx.posed->field(), 20000, 3)) {
    if (fx.posed->field().owner_at_world(q) != arm) continue;
    const auto w = fx.posed->field().weights_at(q);
    if (w.count != 1) continue;  // away from the blend zones
    const glm::dvec3 p = mapper->forward(q);
    REQUIRE(glm::length(p - q) > 5.0);  // the arm really moved
    ++tested;
    const auto m = mapper->map(p);
    if (m && glm::length(*m - q) < 0.05 * test::kMapTestVoxelMm) ++back;
  }
  REQUIRE(tested > 50);
  CHECK(double(back) / double(tested) >= 0.99);
}

TEST_CASE("the seed's sphere and hull methods map rest-pose samples onto their own tissue", "[mapping]") {
  const MappingMode mode = GENERATE(MappingMode::Sphere, MappingMode::Hull);
  auto& fx = test::phantom_rig();
  REQUIRE(fx.posed->set_pose(Pose{}, {.model = BreathModel::None}));
  auto mapper = fx.posed->mapper(mode);
  REQUIRE(mapper);
  if (mode == MappingMode::Sphere) CHECK(mapper->spheres().size() >= fx.posed->rig().skeleton.joints.size());
  if (mode == MappingMode::Hull) CHECK(mapper->hulls().size() >= 10);
  size_t same = 0, total = 0;
  for (const auto& q : test::body_rest_samples(fx.posed->field(), 3000, 5)) {
    ++total;
    const auto m = mapper->map(q);
    if (m && fx.body.label_at_world(*m) == fx.body.label_at_world(q)) ++same;
  }
  INFO(mapping_mode_name(mode) << ": " << same << " of " << total);
  CHECK(double(same) / double(total) >= 0.9);  // rest pose: every bone's inverse is the identity
}

TEST_CASE("convex hulls contain their points and refuse degenerate input", "[mapping]") {
  std::vector<glm::dvec3> cube;
  for (int i = 0; i < 8; ++i) cube.push_back({(i & 1) * 10.0, (i >> 1 & 1) * 10.0, (i >> 2 & 1) * 10.0});
  cube.push_back({5, 5, 5});
  auto hull = rig_map_internal::convex_hull(cube, 3);
  REQUIRE(hull);
  CHECK(hull->joint == 3);
  CHECK(hull->planes.size() >= 6);
  auto inside = [&](glm::dvec3 p) {
    for (const auto& pl : hull->planes)
      if (glm::dot(glm::dvec3(pl), p) > pl.w + 1e-9) return false;
    return true;
  };
  CHECK(inside({5, 5, 5}));
  CHECK(inside({0.5, 9.5, 0.5}));
  CHECK_FALSE(inside({10.5, 5, 5}));
  CHECK_FALSE(inside({5, -0.5, 5}));
  auto flat = rig_map_internal::convex_hull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 2, 0}}, 1);
  REQUIRE_FALSE(flat);
  CHECK(flat.error().message.find("joint 1") != std::string::npos);
  CHECK_FALSE(rig_map_internal::convex_hull({{0, 0, 0}, {1, 0, 0}}, 2));
}

TEST_CASE("a mapper refuses a deformation of another rig and bad options", "[mapping]") {
  auto& fx = test::phantom_rig();
  Deformation wrong = fx.posed->deformation();
  wrong.skinning.pop_back();
  auto m = RestMapper::create(fx.posed->field(), wrong, MappingMode::Inverse);
  REQUIRE_FALSE(m);
  CHECK(m.error().message.find("skinning matrices") != std::string::npos);
  auto bad = RestMapper::create(fx.posed->field(), fx.posed->deformation(), MappingMode::Inverse, nullptr,
                                {.iterations = 0});
  REQUIRE_FALSE(bad);
  auto hull = RestMapper::create(fx.posed->field(), fx.posed->deformation(), MappingMode::Hull, nullptr);
  REQUIRE_FALSE(hull);
  CHECK(hull.error().message.find("skin mesh") != std::string::npos);
}

TEST_CASE("snapping to the posed skin follows it continuously as the pose changes by small steps", "[mapping]") {
  // The chest bent 0 -> 1 degree in 0.05-degree steps under a probe held still over the left flank, its beam
  // oblique to the skin: the skin under it slides and the face must follow in small, even steps (the
  // stepped walk moved it only in half-voxel jumps, 1.5 mm at this voxel size, or not at all).
  auto& fx = test::phantom_rig();
  const ProbePlacement held{.position_mm = {-40.0, 260.0, 1150.0}, .beam = {0.3, -1.0, 0.2}, .lateral = {1.0, 0.3, 0.0}};
  std::vector<double> along, steps;
  for (int k = 0; k <= 20; ++k) {
    Pose pose;
    pose.rotations["chest"] = quat_from_euler_deg({0.05 * k, 0.0, 0.0});
    REQUIRE(fx.posed->set_pose(pose, {.model = BreathModel::None}));
    auto mapper = fx.posed->mapper(MappingMode::Inverse);
    REQUIRE(mapper);
    auto at = snap_to_posed_skin(*mapper, fx.body, held);
    REQUIRE(at);
    const glm::dvec3 b = glm::normalize(held.beam);
    along.push_back(glm::dot(at->position_mm - held.position_mm, b));
    // On the posed skin: a little inside maps to body, a voxel outside does not.
    const auto in = mapper->map(at->position_mm + 0.2 * b);
    REQUIRE(in);
    CHECK(fx.body.label_at_world(*in) != 0);
    const auto out = mapper->map(at->position_mm - test::kMapTestVoxelMm * b);
    CHECK((!out || body_occupancy(fx.body, *out) < 0.5));
    if (k > 0) steps.push_back(std::abs(along[size_t(k)] - along[size_t(k) - 1]));
  }
  std::vector<double> sorted = steps;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2], largest = sorted.back();
  INFO("face moved " << along.back() - along.front() << " mm along the beam; steps median " << median << ", largest "
                     << largest);
  CHECK(std::abs(along.back() - along.front()) > 0.2);  // the skin did slide under the probe
  CHECK(largest <= 4.0 * median + 0.05);
  set_named_pose(fx, "rest");
}
