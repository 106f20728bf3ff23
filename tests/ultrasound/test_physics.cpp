// The physics of the B-mode image, measured on purpose-made phantoms (the "done when" list):
// Rayleigh speckle, axial speckle size vs frequency, attenuation slope, shadowing behind bone and gas,
// interface echo ratio per R, range distortion from the speed of sound.
#include <algorithm>
#include <cmath>

#include <catch2/catch_test_macros.hpp>

#include "gpu_test_util.h"
#include "us_test_util.h"

using namespace sonovox;
using namespace sonovox::test;

namespace {

// Homogeneous soft tissue at the assumed speed, fully developed speckle (mu0 = 1).
const TissueRow kSoft{1, "Soft", 1540, 1060, 0.0, 1.0, 1.0};

// Axial speckle size: the lag (mm) where the envelope's axial autocovariance, averaged over lines,
// first falls below half its zero-lag value.
double axial_speckle_mm(const UltrasoundFrame& f, const ProbeDesc& p, uint32_t l0, uint32_t l1, uint32_t s0, uint32_t s1) {
  const Stats st = region_stats(f, l0, l1, s0, s1);
  std::vector<double> c(64, 0.0);
  for (uint32_t l = l0; l <= l1; ++l)
    for (uint32_t s = s0; s + 63 <= s1; ++s)
      for (uint32_t lag = 0; lag < 64; ++lag) c[lag] += (env(f, l, s) - st.mean) * (env(f, l, s + lag) - st.mean);
  for (uint32_t lag = 1; lag < 64; ++lag) {
    if (c[lag] < 0.5 * c[0]) {
      const double frac = (c[lag - 1] - 0.5 * c[0]) / (c[lag - 1] - c[lag]);  // linear between lags
      return (lag - 1 + frac) * p.depth_mm / p.samples;
    }
  }
  return 64.0 * p.depth_mm / p.samples;
}

}  // namespace

TEST_CASE("fully developed speckle is Rayleigh and its axial size shrinks as the frequency rises", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  const LabelVolume body = make_block(40, 10, 0.5, [](double, double, double) { return uint8_t(1); }, make_table({kSoft}));
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, body));
  ProbeDesc p = linear_probe(60, 256, 60, 1024, 5.0);
  const UltrasoundFrame f = require_scan(scanner, p, top_placement());
  const Stats st = region_stats(f, 20, 235, sample_at(p, 5), sample_at(p, 55));
  INFO("mean " << st.mean << " sd " << st.sd << " over " << st.n << " samples");
  CHECK(std::abs(st.mean / st.sd - 1.91) <= 0.15);

  double size_mm[2];
  const double freqs[2] = {3.0, 6.0};
  for (int i = 0; i < 2; ++i) {
    p.frequency_mhz = freqs[i];
    const UltrasoundFrame g = require_scan(scanner, p, top_placement());
    size_mm[i] = axial_speckle_mm(g, p, 20, 235, sample_at(p, 10), sample_at(p, 50));
  }
  INFO("axial speckle half-width: " << size_mm[0] << " mm at 3 MHz, " << size_mm[1] << " mm at 6 MHz");
  CHECK(size_mm[1] < 0.75 * size_mm[0]);
  CHECK(size_mm[1] > 0.0);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("with TGC flat the mean echo falls with depth at 2 alpha f dB/cm (within 10 %)", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  const TissueRow tissue{1, "Lossy", 1540, 1060, 0.5, 1.0, 1.0};
  const LabelVolume body = make_block(40, 10, 0.5, [](double, double, double) { return uint8_t(1); }, make_table({tissue}));
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, body));
  const ProbeDesc p = linear_probe(60, 192, 80, 1024, 5.0);
  const UltrasoundFrame f = require_scan(scanner, p, top_placement());
  // Mean envelope in 5 mm bands from 10 to 75 mm, in dB; least-squares slope against depth (cm).
  std::vector<double> x, y;
  for (double z = 10; z + 5 <= 75; z += 5) {
    const Stats st = region_stats(f, 10, 181, sample_at(p, z), sample_at(p, z + 5));
    x.push_back((z + 2.5) / 10.0);
    y.push_back(20.0 * std::log10(st.mean));
  }
  double mx = 0, my = 0;
  for (size_t i = 0; i < x.size(); ++i) { mx += x[i]; my += y[i]; }
  mx /= x.size();
  my /= y.size();
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < x.size(); ++i) { sxy += (x[i] - mx) * (y[i] - my); sxx += (x[i] - mx) * (x[i] - mx); }
  const double slope = sxy / sxx;
  const double expected = -2.0 * tissue.attenuation_db_cm_mhz * p.frequency_mhz;
  INFO("slope " << slope << " dB/cm, expected " << expected);
  CHECK(std::abs(slope - expected) <= 0.1 * std::abs(expected));
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("bone and gas cast acoustic shadows: <= 10 % behind bone, <= 5 % behind gas", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  const TissueRow soft{1, "Soft", 1540, 1060, 0.5, 1.0, 1.0};
  const TissueRow bone{84, "BoneCortical", 4080, 1900, 15, 0.8, 0.5};  // the built-in table's bone row
  const TissueRow gas{2, "InternalAir", 343, 1.2, 7.5, 0, 0};
  // Bone plate left (x < -12), gas pocket right (x > 12), both 20..25 mm deep; tissue in between.
  auto label = [](double x, double, double depth) -> uint8_t {
    if (depth >= 20 && depth < 25) {
      if (x < -12) return 84;
      if (x > 12) return 2;
    }
    return 1;
  };
  const LabelVolume body = make_block(40, 10, 0.5, label, make_table({soft, bone, gas}));
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, body));
  const ProbeDesc p = linear_probe(66, 199, 70, 1024, 5.0);
  const UltrasoundFrame f = require_scan(scanner, p, top_placement());
  const uint32_t s0 = sample_at(p, 35), s1 = sample_at(p, 55);
  const double behind_bone = region_stats(f, line_at(p, -30), line_at(p, -18), s0, s1).mean;
  const double beside = region_stats(f, line_at(p, -6), line_at(p, 6), s0, s1).mean;
  const double behind_gas = region_stats(f, line_at(p, 18), line_at(p, 30), s0, s1).mean;
  INFO("behind bone " << behind_bone << ", beside " << beside << ", behind gas " << behind_gas);
  CHECK(behind_bone <= 0.10 * beside);
  CHECK(behind_gas <= 0.05 * beside);
  // The bright line at the bone surface: its peak echo well above the tissue beside it at that depth.
  const uint32_t z0 = sample_at(p, 19), z1 = sample_at(p, 21);
  const double surface = median_peak(f, line_at(p, -30), line_at(p, -18), z0, z1);
  const double tissue = region_stats(f, line_at(p, -6), line_at(p, 6), z0, z1).mean;
  INFO("bone surface peak " << surface << ", tissue beside " << tissue);
  CHECK(surface > 5.0 * tissue);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("the echo at a bone surface is brighter than at fat/muscle by the ratio of their R (within 20 %)", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  // The built-in table's fat, muscle and bone, speckle off so the specular echo is measured alone.
  const TissueRow fat{136, "Fat", 1450, 950, 0.63, 0, 0};
  const TissueRow muscle{180, "Muscle", 1580, 1050, 1.09, 0, 0};
  const TissueRow bone{84, "BoneCortical", 4080, 1900, 15, 0, 0};
  auto label = [](double x, double, double depth) -> uint8_t { return depth < 20 ? 136 : x < 0 ? 180 : 84; };
  const LabelVolume body = make_block(40, 10, 0.5, label, make_table({fat, muscle, bone}));
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, body));
  const ProbeDesc p = linear_probe(60, 161, 40, 1024, 5.0);
  const UltrasoundFrame f = require_scan(scanner, p, top_placement());
  auto r2 = [](double z1, double z2) { return std::pow((z2 - z1) / (z2 + z1), 2); };
  const double predicted = r2(impedance(fat), impedance(bone)) / r2(impedance(fat), impedance(muscle));
  const uint32_t s0 = sample_at(p, 17), s1 = sample_at(p, 25);
  // Envelope peaks squared: intensities.
  const double muscle_peak = median_peak(f, line_at(p, -25), line_at(p, -8), s0, s1);
  const double bone_peak = median_peak(f, line_at(p, 8), line_at(p, 25), s0, s1);
  const double measured = (bone_peak * bone_peak) / (muscle_peak * muscle_peak);
  INFO("intensity ratio bone/muscle surface " << measured << ", R ratio " << predicted);
  CHECK(std::abs(measured / predicted - 1.0) <= 0.2);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("a boundary behind 50 mm of 1450 m/s tissue shows 3.1 mm deeper (within 0.5 mm)", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  const TissueRow slow{1, "Slow", 1450, 1000, 0, 0, 0};
  const TissueRow ref{3, "Reference", 1540, 1000, 0, 0, 0};
  const TissueRow plate{84, "Plate", 4080, 1900, 15, 0, 0};
  // Left half: 50 mm of slow tissue; right half: 50 mm at 1540 m/s; then a bone plate under both.
  auto label = [](double x, double, double depth) -> uint8_t { return depth >= 50 ? 84 : x < 0 ? 1 : 3; };
  const LabelVolume body = make_block(40, 10, 0.5, label, make_table({slow, ref, plate}));
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, body));
  const ProbeDesc p = linear_probe(60, 121, 70, 1024, 5.0);
  const UltrasoundFrame f = require_scan(scanner, p, top_placement());
  double left = 0, right = 0;
  int n = 0;
  for (double x = 10; x <= 25; x += 1.0, ++n) {
    left += peak_depth_mm(f, p, line_at(p, -x), 45, 60);
    right += peak_depth_mm(f, p, line_at(p, x), 45, 60);
  }
  left /= n;
  right /= n;
  const double expected = 50.0 * (1540.0 / 1450.0 - 1.0);
  INFO("boundary at " << left << " mm behind slow tissue, " << right << " mm behind 1540 m/s tissue");
  CHECK(std::abs((left - right) - expected) <= 0.5);
  CHECK(std::abs(right - 50.0) <= 0.5);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("an interface echo moves with the tissue by fractions of a sample (not in sample steps)", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  // Two scatter-free tissues at the same speed (no range distortion), the boundary at 40 mm depth (a
  // voxel face); the probe lowered by off-grid fractions of a sample (0.068 mm): the echo must come up
  // by the same amount. Before the interface was placed by bisection it sat on the sample grid.
  const TissueRow upper{1, "Upper", 1540, 1000, 0.0, 0.0, 0.0};
  const TissueRow lower{2, "Lower", 1540, 1300, 0.0, 0.0, 0.0};
  auto label = [](double, double, double depth) -> uint8_t { return depth >= 40 ? 2 : 1; };
  const LabelVolume body = make_block(20, 10, 0.5, label, make_table({upper, lower}));
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, body));
  const ProbeDesc p = linear_probe(20, 41, 70, 1024, 5.0);
  auto depth_at = [&](double lowered_mm) {
    ProbePlacement at = top_placement(0.0137);
    at.position_mm.z -= lowered_mm;
    const UltrasoundFrame f = require_scan(scanner, p, at);
    double sum = 0;
    for (uint32_t l = 10; l <= 30; ++l) sum += peak_depth_mm(f, p, l, 35, 45);
    return sum / 21.0;
  };
  const double d0 = depth_at(0.0);
  INFO("echo at " << d0 << " mm (interface at 40 mm)");
  CHECK(std::abs(d0 - 40.0) <= 0.05);
  for (double lowered : {0.0123, 0.0291, 0.0417, 0.0538, 0.0652}) {
    const double d = depth_at(lowered);
    INFO("lowered " << lowered << " mm: echo at " << d << " mm, moved " << d0 - d);
    CHECK(std::abs((d0 - d) - lowered) <= 0.008);
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}
