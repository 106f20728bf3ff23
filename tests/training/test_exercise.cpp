// Exercise files and their targets: bad files named by field; the shipped curriculum resolves on the
// phantom and on AustinMan 2 mm with the anatomy where it belongs (windows on the right side of the body,
// on the skin); the geometric score against its definition (Gaussian components) at random angles and
// offsets through the target, falling monotonically with the plane's angle.
#include <cmath>
#include <optional>
#include <random>
#include <utility>

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "sonovox/training/exercise.h"
#include "sonovox/volume/body.h"
#include "sonovox/volume/phantom.h"
#include "test_support.h"

using namespace sonovox;
using Catch::Matchers::ContainsSubstring;

namespace {

const char* kGood = R"({
  "id": "t", "name": "test view",
  "probe": {"type": "convex", "depth_mm": 150},
  "window": {"from": {"centroid": {"tissue": "Kidney", "piece": "right"}}, "toward": "right"},
  "target": {"centre": {"centroid": {"tissue": "Kidney", "piece": "right"}},
             "in_plane": [{"axis": {"tissue": "Kidney", "piece": "right"}}, "left"], "marker": "inferior"},
  "required": [{"tissue": "Kidney", "piece": "right"}]
})";

std::string error_of_parse(const std::string& text) {
  auto s = parse_exercise(text, "x.json");
  return s ? std::string("(parsed)") : s.error().message;
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& axis, double deg) {
  return glm::dvec3(glm::rotate(glm::dmat4(1.0), glm::radians(deg), glm::normalize(axis)) * glm::dvec4(v, 0.0));
}

// The placement that shows the target ideally: image plane = target plane, the centre at the image's
// centre, +x along the marker (or any in-plane direction), the beam from the window side.
ProbePlacement ideal(const ExerciseSpec& spec, const ExerciseTarget& t) {
  const glm::dvec3 n = t.normal;
  glm::dvec3 lateral = t.marker ? *t.marker : glm::normalize(glm::cross(n, glm::dvec3(0.3, 0.5, 0.8)));
  glm::dvec3 beam = glm::normalize(glm::cross(n, lateral));  // in the plane, perpendicular to +x
  if (glm::dot(beam, t.window_outward) > 0) beam = -beam;    // into the body from the window's side
  return {.position_mm = t.centre_mm - 0.5 * spec.probe.depth_mm * beam, .beam = beam, .lateral = lateral};
}

// kGood resolved on the phantom at 4 mm.
std::pair<std::optional<ExerciseSpec>, std::optional<ExerciseTarget>> good_view() {
  auto body = make_phantom({.voxel_mm = 4.0});
  REQUIRE(body.ok());
  auto spec = parse_exercise(kGood, "x.json");
  REQUIRE(spec.ok());
  auto t = resolve_exercise(*spec, *body);
  REQUIRE(t.ok());
  return {*spec, *t};
}

double gauss(double x, double tol) { return std::exp(-0.5 * (x / tol) * (x / tol)); }

void check_curriculum(const LabelVolume& body, const char* what) {
  const std::vector<std::string> names = exercise_names();
  for (const std::string& id : names) {
    INFO(what << ": " << id);
    auto spec = load_exercise(id);
    REQUIRE(spec.ok());
    CHECK(spec->id == id);
    auto t = resolve_exercise(*spec, body);
    if (!t) FAIL(t.error().message);
    CHECK(std::abs(glm::length(t->normal) - 1.0) < 1e-9);
    // The window is on the skin: body there, outside a few mm further out.
    CHECK(body.label_at_world(t->window_centre_mm) != 0);
    CHECK(body.label_at_world(t->window_centre_mm + 4.0 * body.voxel_mm() * t->window_outward) == 0);
    CHECK(body.label_at_world(t->centre_mm) != 0);
    const double depth = glm::length(t->centre_mm - t->window_centre_mm);
    INFO("target " << depth << " mm below the window");
    CHECK(depth < spec->probe.depth_mm);
    // Where the anatomy says the window is: the right flank for the right kidney and Morison's pouch,
    // the left for the spleen, the front for the pelvis, the liver, the aorta.
    const glm::dvec3 out = t->window_outward;
    if (id == "fast_ruq" || id == "kidney_right_long") CHECK(out.y < -0.9);
    if (id == "fast_luq") CHECK(out.y > 0.9);
    if (id == "pelvic_transverse" || id == "pelvic_sagittal" || id == "liver_long" || id == "aorta_transverse") CHECK(out.x > 0.9);
    CHECK(t->required_labels.size() == spec->required.size());
    // Its ideal placement scores 100.
    const ProbePlacement at = ideal(*spec, *t);
    CHECK(score_geometry(*spec, *t, spec->probe, at).score > 99.9);
  }
  CHECK(names.size() >= 10);
}

}  // namespace

TEST_CASE("exercise files: bad ones are refused naming the field", "[cpu]") {
  REQUIRE(parse_exercise(kGood, "x.json").ok());
  CHECK_THAT(error_of_parse("{\"id\": "), ContainsSubstring("x.json: not valid JSON"));
  CHECK_THAT(error_of_parse(replaced(kGood, "\"name\"", "\"nmae\"")), ContainsSubstring("unknown key 'nmae'"));
  CHECK_THAT(error_of_parse(replaced(kGood, "\"toward\": \"right\"", "\"toward\": \"rigth\"")),
             ContainsSubstring("window.toward: unknown body axis 'rigth'"));
  CHECK_THAT(error_of_parse(replaced(kGood, "\"piece\": \"right\"}}, \"toward\"", "\"piece\": \"middle\"}}, \"toward\"")),
             ContainsSubstring("window.from.centroid.piece"));
  CHECK_THAT(error_of_parse(replaced(kGood, "\"depth_mm\": 150", "\"depth_mm\": -3")), ContainsSubstring("probe: depth_mm"));
  CHECK_THAT(error_of_parse(replaced(kGood, "\"type\": \"convex\"", "\"type\": \"round\"")), ContainsSubstring("probe.type"));
  CHECK_THAT(error_of_parse(replaced(kGood, "\"in_plane\"", "\"normal\": \"left\", \"in_plane\"")),
             ContainsSubstring("target: needs exactly one of \"normal\""));
  CHECK_THAT(error_of_parse(replaced(kGood, "[{\"tissue\": \"Kidney\", \"piece\": \"right\"}]\n", "[]\n")),
             ContainsSubstring("required: expected a non-empty list"));
  CHECK_THAT(load_exercise("no_such_view").error().message, ContainsSubstring("no exercise 'no_such_view' (shipped: fast_ruq"));

  auto body = make_phantom({.voxel_mm = 4.0});
  REQUIRE(body.ok());
  auto unknown = parse_exercise(replaced(kGood, "\"required\": [{\"tissue\": \"Kidney\"", "\"required\": [{\"tissue\": \"Kidny\""), "x.json");
  REQUIRE(unknown.ok());
  CHECK_THAT(resolve_exercise(*unknown, *body).error().message, ContainsSubstring("required[0]: unknown tissue 'Kidny'"));
  auto flat = parse_exercise(replaced(kGood, "\"left\"], \"marker\"", "{\"axis\": {\"tissue\": \"Kidney\", \"piece\": \"right\"}, \"negate\": true}], \"marker\""), "x.json");
  REQUIRE(flat.ok());
  CHECK_THAT(resolve_exercise(*flat, *body).error().message, ContainsSubstring("target.in_plane: the two directions are 0"));
  auto one = parse_exercise(replaced(kGood, "{\"centroid\": {\"tissue\": \"Kidney\", \"piece\": \"right\"}}, \"toward\"",
                                     "{\"centroid\": {\"tissue\": \"Liver\", \"piece\": \"left\"}}, \"toward\""), "x.json");
  REQUIRE(one.ok());
  CHECK_THAT(resolve_exercise(*one, *body).error().message, ContainsSubstring("window.from.centroid: \"left\"/\"right\" needs two pieces of Liver"));
}

TEST_CASE("the geometric score is its definition: Gaussian in the plane's angle, distance and offset, monotonic in the angle", "[cpu]") {
  const auto [spec, t] = good_view();
  const ProbePlacement at = ideal(*spec, *t);
  const ExerciseScore best = score_geometry(*spec, *t, spec->probe, at);
  CHECK(best.score == Catch::Approx(100.0).margin(1e-6));
  const ProbeFrame f = make_probe_frame(at);
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Fanning (about the lateral axis) through the target by an arbitrary angle: only the plane turns.
  double previous = 101.0;
  for (double deg = 0.37; deg < 60.0; deg += 2.0 + u(rng)) {
    ProbePlacement p = at;
    p.beam = rotate(f.beam, f.lateral, deg);
    p.position_mm = t->centre_mm - 0.5 * spec->probe.depth_mm * p.beam;
    const ExerciseScore s = score_geometry(*spec, *t, spec->probe, p);
    INFO("fan " << deg << " deg");
    CHECK(s.plane_angle_deg == Catch::Approx(deg).margin(1e-6));
    CHECK(s.score == Catch::Approx(100.0 * gauss(deg, spec->tolerance_angle_deg)).margin(1e-6));
    CHECK(s.score < previous);
    previous = s.score;
  }
  // Sliding out of the plane by d: the distance component only; along the image: the offset only.
  for (int k = 0; k < 5; ++k) {
    const double d = 40.0 * u(rng);
    ProbePlacement out = at, along = at;
    out.position_mm += d * f.elevation;
    along.position_mm += d * f.lateral;
    CHECK(score_geometry(*spec, *t, spec->probe, out).score == Catch::Approx(100.0 * gauss(d, spec->tolerance_distance_mm)).margin(1e-6));
    CHECK(score_geometry(*spec, *t, spec->probe, along).score ==
          Catch::Approx(100.0 * gauss(d, 2.0 * spec->tolerance_distance_mm)).margin(1e-6));
  }
  // The issue's moves away: 30 degrees about the beam, a 20 mm slide, a 20 degree fan: >= 30 points lost.
  ProbePlacement turned = at, slid = at, fanned = at;
  turned.lateral = rotate(f.lateral, f.beam, 30.0);
  slid.position_mm += 20.0 * f.elevation;
  fanned.beam = rotate(f.beam, f.lateral, 20.0);
  for (const ProbePlacement& p : {turned, slid, fanned}) CHECK(score_geometry(*spec, *t, spec->probe, p).score <= 70.0);
  // The marker the wrong way round: a mirrored image.
  ProbePlacement mirrored = at;
  mirrored.lateral = -f.lateral;
  CHECK(score_geometry(*spec, *t, spec->probe, mirrored).score < 2.0);
}

TEST_CASE("the shipped curriculum resolves on the phantom with the anatomy where it belongs", "[cpu]") {
  auto body = make_phantom({.voxel_mm = 2.0});
  REQUIRE(body.ok());
  check_curriculum(*body, "phantom");
}

TEST_CASE("the shipped curriculum resolves on AustinMan 2 mm with the anatomy where it belongs", "[cpu][austinman]") {
  SVX_REQUIRE_AUSTINMAN(folder, "2mm");
  auto body = load_body(folder);
  REQUIRE(body.ok());
  check_curriculum(*body, "AustinMan 2 mm");
}

TEST_CASE("following the hints reaches every shipped view from random nearby starts", "[cpu]") {
  auto body = make_phantom({.voxel_mm = 4.0});
  REQUIRE(body.ok());
  std::mt19937 rng(91);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const std::string& id : exercise_names()) {
    INFO(id);
    auto spec = load_exercise(id);
    REQUIRE(spec.ok());
    auto t = resolve_exercise(*spec, *body);
    REQUIRE(t.ok());
    const ProbePlacement best = ideal(*spec, *t);
    CHECK(exercise_hints(*spec, *t, best).empty());  // at the view: nothing to do
    for (int trial = 0; trial < 8; ++trial) {
      // Turned 10-35 degrees about a random axis through the face and slid 5-25 mm along the skin (across
      // the beam: the face stays on the skin, so the target's depth does not change).
      const glm::dvec3 b = glm::normalize(best.beam);
      glm::dvec3 axis(u(rng), u(rng), u(rng)), slide(u(rng), u(rng), u(rng));
      axis = glm::normalize(axis);
      slide -= glm::dot(slide, b) * b;
      slide = glm::normalize(slide) * (15.0 + 10.0 * u(rng));
      const double deg = 22.5 + 12.5 * u(rng);
      ProbePlacement at = apply_hint(best, {ExerciseHint::Kind::Rotate, axis, deg, {}});
      at.position_mm += slide;
      const double start = score_geometry(*spec, *t, spec->probe, at).score;
      for (int round = 0; round < 3; ++round)
        for (const ExerciseHint& h : exercise_hints(*spec, *t, at)) {
          CHECK_FALSE(h.text.empty());
          at = apply_hint(at, h);
        }
      const ExerciseScore e = score_geometry(*spec, *t, spec->probe, at);
      const double end = e.score;
      INFO("trial " << trial << ": score " << start << " -> " << end << " (plane " << e.plane_angle_deg << " deg, "
                    << e.plane_distance_mm << " mm off, " << e.centre_offset_mm << " mm from the centre, marker "
                    << e.marker_angle_deg << " deg)");
      CHECK(end >= spec->pass_score);
    }
  }
}

TEST_CASE("hints name the movement: a turn about the beam is one rotation back, an off-plane slide one slide", "[cpu]") {
  const auto [spec, t] = good_view();
  const ProbePlacement best = ideal(*spec, *t);
  const ProbeFrame f = make_probe_frame(best);
  // Turned 30 degrees clockwise (right-handed about the beam, seen from above): back is counter-clockwise.
  const ProbePlacement turned = apply_hint(best, {ExerciseHint::Kind::Rotate, f.beam, 30.0, {}});
  auto h = exercise_hints(*spec, *t, turned);
  REQUIRE(h.size() == 1);
  CHECK(h[0].kind == ExerciseHint::Kind::Rotate);
  CHECK(h[0].amount == Catch::Approx(-30.0).margin(1e-6));
  CHECK_THAT(h[0].text, ContainsSubstring("rotate the probe 30 deg counter-clockwise"));
  // The file's "marker": "inferior" puts the image's +x to the feet: the probe's marker to the head.
  CHECK_THAT(h[0].text, ContainsSubstring("its marker toward the head"));
  // 17 mm off the target's plane: one slide of 17 mm back onto it, named by the body direction.
  ProbePlacement off = best;
  off.position_mm -= 17.0 * f.elevation;
  h = exercise_hints(*spec, *t, off);
  REQUIRE(h.size() == 1);
  CHECK(h[0].kind == ExerciseHint::Kind::Slide);
  CHECK(h[0].amount == Catch::Approx(17.0).margin(1e-6));
  CHECK(glm::dot(h[0].axis, f.elevation) == Catch::Approx(1.0).margin(1e-9));
  CHECK_THAT(h[0].text, ContainsSubstring("slide 17 mm toward the"));
  // Tilted 20 degrees about the lateral axis: one tilt back.
  const ProbePlacement fanned = apply_hint(best, {ExerciseHint::Kind::Tilt, f.lateral, 20.0, {}});
  h = exercise_hints(*spec, *t, fanned);
  REQUIRE_FALSE(h.empty());
  CHECK(h[0].kind == ExerciseHint::Kind::Tilt);
  CHECK(h[0].amount == Catch::Approx(-20.0).margin(1e-6));
}
