// CPU-only: probe validation (bad input gives errors naming what was wrong), scan-line geometry, the fan's
// place in the image, snapping to the skin, the PSF model's internals.
#include <cmath>
#include <limits>

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include "ultrasound/ultrasound_internal.h"
#include "us_test_util.h"

using namespace sonovox;
using Catch::Matchers::ContainsSubstring;
namespace usi = sonovox::ultrasound_internal;

namespace {
std::string error_of(const Status& st) { return st ? std::string() : st.error().message; }
}  // namespace

TEST_CASE("unknown probe types and out-of-range parameters are refused with the parameter's name", "[cpu]") {
  auto t = parse_probe_type("sector");
  REQUIRE_FALSE(t.ok());
  CHECK_THAT(t.error().message, ContainsSubstring("sector") && ContainsSubstring("convex, linear or phased"));
  CHECK(parse_probe_type("phased").value() == ProbeType::Phased);

  for (ProbeType type : {ProbeType::Convex, ProbeType::Linear, ProbeType::Phased}) CHECK(validate(probe_preset(type)).ok());
  struct Case { const char* want; void (*edit)(ProbeDesc&); };
  const Case cases[] = {
      {"depth_mm", [](ProbeDesc& p) { p.depth_mm = 0; }},
      {"depth_mm", [](ProbeDesc& p) { p.depth_mm = -5; }},
      {"depth_mm", [](ProbeDesc& p) { p.depth_mm = std::numeric_limits<double>::quiet_NaN(); }},
      {"frequency_mhz", [](ProbeDesc& p) { p.frequency_mhz = std::numeric_limits<double>::infinity(); }},
      {"bandwidth", [](ProbeDesc& p) { p.bandwidth = 0; }},
      {"bandwidth", [](ProbeDesc& p) { p.bandwidth = std::numeric_limits<double>::quiet_NaN(); }},
      {"lines", [](ProbeDesc& p) { p.lines = 5000; }},
      {"lines", [](ProbeDesc& p) { p.lines = 1; }},
      {"lines x samples", [](ProbeDesc& p) { p.lines = 1024; p.samples = 4096; }},
      {"elevation_samples", [](ProbeDesc& p) { p.elevation_samples = 0; }},
      {"tgc_db[3]", [](ProbeDesc& p) { p.tgc_db[3] = std::nan(""); }},
      {"unknown probe type", [](ProbeDesc& p) { p.type = static_cast<ProbeType>(7); }},
      {"field_of_view_deg", [](ProbeDesc& p) { p.type = ProbeType::Phased; p.field_of_view_deg = 120; }},
  };
  for (const Case& c : cases) {
    ProbeDesc p = probe_preset(ProbeType::Convex);
    c.edit(p);
    INFO(c.want);
    CHECK_THAT(error_of(validate(p)), ContainsSubstring(c.want));
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THAT(error_of(validate(ProbePlacement{.position_mm = {nan, 0, 0}})), ContainsSubstring("position"));
  CHECK_THAT(error_of(validate(ProbePlacement{.beam = {0, 0, 0}})), ContainsSubstring("beam"));
  CHECK_THAT(error_of(validate(ProbePlacement{.beam = {0, 0, 1}, .lateral = {0, 0, 2}})), ContainsSubstring("parallel"));
}

TEST_CASE("scan lines: convex from a virtual apex, phased from one point, linear parallel", "[cpu]") {
  const ProbeFrame f = make_probe_frame({.position_mm = {10, 20, 30}, .beam = {0, 0, -2}, .lateral = {1, 0, 0.3}});
  CHECK(glm::length(f.lateral) == Catch::Approx(1.0));
  CHECK(glm::dot(f.lateral, f.beam) == Catch::Approx(0.0).margin(1e-12));
  ProbeDesc convex = probe_preset(ProbeType::Convex);
  const glm::dvec3 apex = f.position_mm - convex.radius_mm * f.beam;
  for (uint32_t l : {0u, 77u, convex.lines - 1}) {
    const ScanLine s = scan_line(convex, f, l);
    CHECK(glm::length(s.origin_mm - apex) == Catch::Approx(convex.radius_mm));
    CHECK(glm::length(glm::normalize(s.origin_mm - apex) - s.direction) < 1e-9);
  }
  const double first = std::acos(glm::dot(scan_line(convex, f, 0).direction, f.beam)) * 180 / 3.14159265358979;
  CHECK(first == Catch::Approx(30.0));
  ProbeDesc phased = probe_preset(ProbeType::Phased);
  CHECK(glm::length(scan_line(phased, f, 0).origin_mm - f.position_mm) < 1e-9);
  ProbeDesc linear = probe_preset(ProbeType::Linear);
  const ScanLine l0 = scan_line(linear, f, 0), l1 = scan_line(linear, f, linear.lines - 1);
  CHECK(glm::length(l1.origin_mm - l0.origin_mm) == Catch::Approx(linear.width_mm));
  CHECK(glm::length(l0.direction - f.beam) < 1e-12);
  CHECK(line_spacing_mm(linear, 10) == Catch::Approx(linear.width_mm / (linear.lines - 1)));
}

TEST_CASE("the fan fits the image and its reported pixel geometry matches the scan lines' ends", "[cpu]") {
  for (ProbeType type : {ProbeType::Convex, ProbeType::Phased, ProbeType::Linear}) {
    ProbeDesc p = probe_preset(type);
    p.image_width = 400;
    p.image_height = 300;
    const FanGeometry g = fan_geometry(p);
    const ProbeFrame f = make_probe_frame({});
    for (uint32_t l : {0u, p.lines / 2, p.lines - 1}) {
      const ScanLine s = scan_line(p, f, l);
      for (double d : {0.0, p.depth_mm}) {
        const double x = (s.u_mm + d * s.du - g.u0_mm) / g.mm_per_px;
        const double y = (s.v_mm + d * s.dv - g.v0_mm) / g.mm_per_px;
        CHECK(x >= -0.51);
        CHECK(x <= p.image_width - 0.49);
        CHECK(y >= -0.51);
        CHECK(y <= p.image_height - 0.49);
        if (type == ProbeType::Linear) continue;
        // The same point from the JSON's apex / radius / angle description.
        const double r = d + (type == ProbeType::Convex ? p.radius_mm : 0.0);
        const double th = g.angle_deg[0] + (g.angle_deg[1] - g.angle_deg[0]) * l / (p.lines - 1);
        const double rad = th * 3.14159265358979 / 180;
        CHECK(g.apex_px[0] + r / g.mm_per_px * std::sin(rad) == Catch::Approx(x).margin(1e-6));
        CHECK(g.apex_px[1] + r / g.mm_per_px * std::cos(rad) == Catch::Approx(y).margin(1e-6));
      }
    }
    if (type == ProbeType::Linear) {
      CHECK(g.x_px[1] - g.x_px[0] == Catch::Approx(p.width_mm / g.mm_per_px));
      CHECK(g.y_px[1] - g.y_px[0] == Catch::Approx(p.depth_mm / g.mm_per_px));
    }
  }
}

TEST_CASE("snap to skin puts the face on the first tissue along the beam, from outside or inside", "[cpu]") {
  const TissueTable table = test::make_table({{1, "Soft", 1540, 1060, 0.5, 1, 1}});
  const LabelVolume body = test::make_block(20, 20, 1.0, [](double, double, double) { return uint8_t(1); }, table);
  for (double start : {test::kTopMm + 30.0, test::kTopMm - 15.0}) {
    auto s = snap_to_skin(body, {.position_mm = {2, 3, start}, .beam = {0, 0, -1}, .lateral = {1, 0, 0}});
    REQUIRE(s.ok());
    CHECK(std::abs(s->position_mm.z - test::kTopMm) <= 0.5);
    CHECK(s->position_mm.x == 2);
    CHECK(body.label_at_world(s->position_mm + glm::dvec3(0, 0, -0.5)) == 1);
  }
  auto miss = snap_to_skin(body, {.position_mm = {500, 0, 60}, .beam = {0, 0, -1}, .lateral = {1, 0, 0}}, 100);
  REQUIRE_FALSE(miss.ok());
  CHECK(miss.error().code == ErrorCode::NotFound);
}

TEST_CASE("snap to skin follows a sloped, voxel-stepped skin continuously, on its smooth surface", "[cpu]") {
  // A skin plane at depth 10 + 0.3 x (mm), stored as 1 mm voxels: a staircase of 1/0.3 mm terraces. The
  // probe looking straight down from off-grid points 0.037 mm apart: the face must land within half a voxel
  // of the plane and move continuously, as a skin does (the trilinear iso-surface undulates about the plane
  // with slopes up to ~2, so 0.037 mm of x moves it at most ~0.075 mm), never by a step of the walk (the
  // stepped walk jumped a quarter voxel, 0.25 mm, at a time).
  const TissueTable table = test::make_table({{1, "Soft", 1540, 1060, 0.5, 1, 1}});
  const LabelVolume body = test::make_block(
      20, 20, 1.0, [](double x, double, double depth) { return uint8_t(depth >= 10.0 + 0.3 * x ? 1 : 0); }, table);
  double prev = 0.0, worst_jump = 0.0, worst_off = 0.0;
  for (int k = 0; k <= 160; ++k) {
    const double x = -3.0 + 0.0371 * k;
    auto s = snap_to_skin(body, {.position_mm = {x, 0.413, test::kTopMm + 5.0}, .beam = {0, 0, -1}, .lateral = {1, 0, 0}});
    REQUIRE(s.ok());
    const double depth = test::kTopMm - s->position_mm.z;
    worst_off = std::max(worst_off, std::abs(depth - (10.0 + 0.3 * x)));
    if (k > 0) worst_jump = std::max(worst_jump, std::abs(depth - prev));
    prev = depth;
    CHECK(body_occupancy(body, s->position_mm) >= 0.5);
  }
  INFO("largest departure from the plane " << worst_off << " mm; largest step " << worst_jump << " mm");
  CHECK(worst_off <= 0.5);
  CHECK(worst_jump <= 0.1);
}

TEST_CASE("PSF model: a peak-normalised axial pulse that shortens with frequency; lateral width set by the focus", "[cpu]") {
  ProbeDesc p = probe_preset(ProbeType::Linear);
  p.depth_mm = 40;
  p.samples = 1024;
  p.frequency_mhz = 4.0;
  const usi::AxialKernel k4 = usi::axial_kernel(p);
  p.frequency_mhz = 8.0;
  const usi::AxialKernel k8 = usi::axial_kernel(p);
  REQUIRE(k4.taps.size() % 2 == 1);
  CHECK(k4.taps[k4.taps.size() / 2].x == Catch::Approx(1.0f));
  CHECK(k4.taps.size() > k8.taps.size());
  // The diffuse kernel is the pulse less the speckle pre-filter: Gaussian widths add in quadrature.
  const size_t mid = k4.taps.size() / 2;
  const double dz4 = p.depth_mm / p.samples;
  const glm::vec4 d1 = k4.taps[mid + 1];
  const double diffuse_sigma = dz4 / std::sqrt(-2.0 * std::log(std::hypot(double(d1.z), double(d1.w))));
  const double pre = usi::speckle_model(p).axial_sigma_mm;
  CHECK(pre > 0.0);
  // The pulse: a Gaussian whose pulse-echo spectrum is `bandwidth` x f0 wide at -6 dB (sigma_f = B f0 /
  // 2.3548), i.e. an envelope sigma of c / (4 pi sigma_f) in depth.
  const double sigma_f = p.bandwidth * 4.0 / (2.0 * std::sqrt(2.0 * std::log(2.0)));
  CHECK(std::hypot(diffuse_sigma, pre) == Catch::Approx(1.54 / (4.0 * 3.14159265358979 * sigma_f)).epsilon(1e-3));
  // Its input is correlated over the pre-filter's width, so its scale is below the white-noise one.
  double energy = 0;
  for (auto t : k4.taps) energy += double(t.z) * t.z + double(t.w) * t.w;
  CHECK(energy * k4.diffuse_scale * k4.diffuse_scale < 0.9);
  CHECK(energy * k4.diffuse_scale * k4.diffuse_scale > 0.2);
  // Carrier: the phase advances 4 pi dz / lambda per tap (two-way).
  const auto c = k4.taps[k4.taps.size() / 2 + 1];
  const double dz = p.depth_mm / p.samples, lambda = 1.54 / 4.0;
  CHECK(std::atan2(c.y, c.x) == Catch::Approx(std::remainder(4 * 3.14159265358979 * dz / lambda, 2 * 3.14159265358979)).margin(1e-4));
  p.frequency_mhz = 5.0;
  p.focal_depth_mm = 30;
  p.aperture_mm = 10;
  CHECK(usi::lateral_sigma0_mm(p) * 2.3548 == Catch::Approx(0.886 * 1.54 / 5.0 * 3.0).epsilon(1e-3));  // sinc^2's -6 dB
  CHECK(usi::physical_samples(p) > p.samples);
}
