// ScanSession (engine/session), the one chain every host drives: the identity in the rest pose, the rig's
// GPU mapping once the body is posed or breathes, the posed skin for snapping, and back at rest the rest
// frame bit for bit; without a rig only the rest pose scans.
#include <string>

#include <catch2/catch_test_macros.hpp>

#include "gpu_test_util.h"
#include "mapping_fixture.h"
#include "sonovox/session/scan_session.h"

using namespace sonovox;

namespace {

ProbeDesc small_probe() {
  ProbeDesc p = probe_preset(ProbeType::Convex);
  p.lines = 64;
  p.samples = 256;
  p.image_width = p.image_height = 96;
  return p;
}

// The liver view of the CLI tests: on the right flank, beam into the body.
const ProbePlacement kFlank{.position_mm = {250.0, -70.0, 1150.0}, .beam = {-1.0, 0.0, 0.0}, .lateral = {0.0, 0.0, 1.0}};

PosedBody phantom_posed_body(const LabelVolume& body) {
  auto spec = load_rig_spec("phantom");
  REQUIRE(spec);
  auto posed = PosedBody::create(body, std::move(*spec));
  REQUIRE(posed);
  return std::move(*posed);
}

size_t differing(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  REQUIRE(a.size() == b.size());
  size_t n = 0;
  for (size_t i = 0; i < a.size(); ++i) n += a[i] != b[i];
  return n;
}

}  // namespace

TEST_CASE("scan session: identity at rest, the rig's mapping when posed, the rest frame back bit for bit",
          "[session][vulkan]") {
  auto& fx = test::phantom_rig();
  auto ctx = gpu::test::make_test_context();
  auto session = SVX_REQUIRE_OK(ScanSession::create(ctx, fx.body, phantom_posed_body(fx.body)));
  REQUIRE(session.has_rig());
  CHECK(session.mapping_is_identity());
  CHECK(session.mapper() == nullptr);
  CHECK(std::string(session.scanner().mapping().name()) == "identity");

  const ProbeDesc probe = small_probe();
  const ProbePlacement rest_at = SVX_REQUIRE_OK(session.snap_to_skin(kFlank));
  CHECK(rest_at.position_mm.x < kFlank.position_mm.x - 10.0);  // moved in from the air onto the flank
  const UltrasoundFrame rest = SVX_REQUIRE_OK(session.scan(probe, rest_at));
  CHECK(session.timings().scan_ms > 0.0);

  // Twisted and half inhaled: the rig's inverse mapping, a mapper, other tissue under the same probe.
  auto twist = load_pose_spec("torso_twist_30");
  REQUIRE(twist);
  SVX_REQUIRE_OK(session.set_pose(*twist, {.phase = 0.5, .model = BreathModel::OrganMotion}));
  CHECK_FALSE(session.mapping_is_identity());
  REQUIRE(session.mapper() != nullptr);
  CHECK(std::string(session.scanner().mapping().name()) == "inverse");
  const ProbePlacement posed_at = SVX_REQUIRE_OK(session.snap_to_skin(kFlank));
  const UltrasoundFrame posed = SVX_REQUIRE_OK(session.scan(probe, posed_at));
  CHECK(differing(rest.labels, posed.labels) > rest.labels.size() / 50);
  // to_rest is the mapper's map, and the snapped point lies on the posed skin: just outside is air.
  const glm::dvec3 p = posed_at.position_mm + 5.0 * glm::normalize(posed_at.beam);
  const auto q = session.to_rest(p);
  const auto q_ref = session.mapper()->map(p);
  REQUIRE(q.has_value() == q_ref.has_value());
  if (q) CHECK(glm::length(*q - *q_ref) == 0.0);
  const auto before = session.to_rest(posed_at.position_mm - 3.0 * glm::normalize(posed_at.beam));
  CHECK((!before || fx.body.label_at_world(*before) == 0));

  SVX_REQUIRE_OK(session.set_mapping_mode(MappingMode::Sphere));
  CHECK(std::string(session.scanner().mapping().name()) == "sphere");
  SVX_REQUIRE_OK(session.set_mapping_mode(MappingMode::Inverse));

  // Back in the rest pose, exhaled: the identity again, and the very frame of the start.
  SVX_REQUIRE_OK(session.set_pose(Pose{}, {.phase = 0.0}));
  CHECK(session.mapping_is_identity());
  CHECK(session.mapper() == nullptr);
  const ProbePlacement again_at = SVX_REQUIRE_OK(session.snap_to_skin(kFlank));
  CHECK(again_at.position_mm == rest_at.position_mm);
  const UltrasoundFrame again = SVX_REQUIRE_OK(session.scan(probe, again_at));
  CHECK(differing(rest.labels, again.labels) == 0);
  CHECK(differing(rest.image, again.image) == 0);
}

TEST_CASE("scan session without a rig scans the rest pose only; a rig of another volume is refused",
          "[session][vulkan]") {
  auto& fx = test::phantom_rig();
  auto ctx = gpu::test::make_test_context();
  auto session = SVX_REQUIRE_OK(ScanSession::create(ctx, fx.body));
  CHECK_FALSE(session.has_rig());
  CHECK(session.posed() == nullptr);
  SVX_REQUIRE_OK(session.set_pose(Pose{}, {.phase = 0.0}));
  SVX_REQUIRE_OK(session.set_pose(Pose{}, {.phase = 0.3, .model = BreathModel::None}));  // no breath model: rest
  auto raised = load_pose_spec("arms_raised_90");
  REQUIRE(raised);
  auto posed = session.set_pose(*raised, {});
  REQUIRE_FALSE(posed);
  CHECK(posed.error().code == ErrorCode::InvalidArgument);
  CHECK(posed.error().message.find("need a rig") != std::string::npos);
  auto breathing = session.set_pose(Pose{}, {.phase = 0.3});
  REQUIRE_FALSE(breathing);
  CHECK(breathing.error().code == ErrorCode::InvalidArgument);
  CHECK(session.mapping_is_identity());
  SVX_REQUIRE_OK(session.scan(small_probe(), SVX_REQUIRE_OK(session.snap_to_skin(kFlank))));

  auto other = make_phantom({.voxel_mm = 8.0});
  REQUIRE(other);
  auto wrong = session.attach_rig(phantom_posed_body(*other));
  REQUIRE_FALSE(wrong);
  CHECK(wrong.error().code == ErrorCode::InvalidArgument);
  CHECK_FALSE(session.has_rig());
}
