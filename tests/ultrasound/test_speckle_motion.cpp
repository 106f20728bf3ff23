// Speckle that belongs to the tissue, for any move (issue 23; ../shared/speckle.md): in-plane moves that do
// not line up with the sample grid keep the pattern (it translates), an elevational move decorrelates it
// as fully developed speckle through the probe's slice predicts, and the speckle has the PSF's size.
// Moves, angles and offsets are arbitrary (drawn from a fixed-seed generator), never whole sample spacings.
#include <algorithm>
#include <cmath>
#include <random>

#include <catch2/catch_test_macros.hpp>

#include "gpu_test_util.h"
#include "sonovox/volume/phantom.h"
#include "ultrasound/ultrasound_internal.h"
#include "speckle_test_util.h"
#include "us_test_util.h"

using namespace sonovox;
using namespace sonovox::test;
namespace usi = sonovox::ultrasound_internal;

namespace {

constexpr uint8_t kLiver = 108;

glm::dvec3 unit(glm::dvec3 v) { return v / std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }

struct MoveNcc {
  double aligned, unaligned;
};
// The probe moved by `delta` mm along its lateral (axis 0: image x) or beam axis (axis 1: image y): for
// each pixel set, the NCC of the new image with `amp_a` as it is and after the best sub-pixel shift along
// the move (the tissue moved by -delta in the image: b(x) = a(x + delta)).
std::vector<MoveNcc> after_move(Scanner& scanner, const ProbeDesc& p, const ProbePlacement& at, double delta, int axis,
                                const std::vector<double>& amp_a, const UltrasoundFrame& a,
                                const std::vector<std::vector<uint32_t>>& regions) {
  const ProbeFrame frame = make_probe_frame(at);
  ProbePlacement moved = at;
  moved.position_mm += delta * (axis == 0 ? frame.lateral : frame.beam);
  const std::vector<double> amp_b = amplitude(require_scan(scanner, p, moved), p);
  std::vector<MoveNcc> out;
  for (const auto& px : regions)
    out.push_back({best_ncc(amp_a, amp_b, a.width, px, delta / a.fan.mm_per_px, axis), shifted_ncc(amp_a, amp_b, a.width, px, 0.0, axis)});
  return out;
}

// Normalised autocovariance of the intensity along lines (lag in samples) or across lines (lag in lines),
// over lines [l0, l1] and samples [s0, s1]; the lag (fractional) where it first falls to 0.5.
double half_lag(const UltrasoundFrame& f, uint32_t l0, uint32_t l1, uint32_t s0, uint32_t s1, bool across) {
  double mean = 0;
  size_t n = 0;
  for (uint32_t l = l0; l <= l1; ++l)
    for (uint32_t s = s0; s <= s1; ++s, ++n) mean += double(env(f, l, s)) * env(f, l, s);
  mean /= n;
  auto cov = [&](uint32_t lag) {
    double c = 0;
    size_t m = 0;
    for (uint32_t l = l0; l + (across ? lag : 0) <= l1; ++l)
      for (uint32_t s = s0; s + (across ? 0 : lag) <= s1; ++s, ++m) {
        const double a = double(env(f, l, s)) * env(f, l, s);
        const double b = across ? double(env(f, l + lag, s)) * env(f, l + lag, s) : double(env(f, l, s + lag)) * env(f, l, s + lag);
        c += (a - mean) * (b - mean);
      }
    return c / m;
  };
  const double c0 = cov(0);
  double prev = 1.0;
  for (uint32_t lag = 1; lag < 64; ++lag) {
    const double c = cov(lag) / c0;
    if (c < 0.5) return lag - 1 + (prev - 0.5) / (prev - c);
    prev = c;
  }
  return 64.0;
}

// Homogeneous soft tissue at the assumed speed, fully developed speckle (mu0 = 1), no attenuation.
LabelVolume soft_block(double half_x, double half_y) {
  const TissueRow soft{1, "Soft", 1540, 1060, 0.0, 1.0, 1.0};
  return make_block(half_x, half_y, 0.5, [](double, double, double) { return uint8_t(1); }, make_table({soft}));
}

}  // namespace

TEST_CASE("in-plane probe moves of 0.1 to 0.5 mm keep the liver's speckle: NCC after sub-pixel alignment >= 0.9 (0.8 at 0.5 mm), convex and linear, three depths", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  auto phantom = make_phantom({.voxel_mm = 2.0});
  REQUIRE(phantom.ok());
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, *phantom));
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  for (const ProbeType type : {ProbeType::Convex, ProbeType::Linear}) {
    ProbeDesc p = probe_preset(type);
    p.depth_mm = type == ProbeType::Convex ? 180 : 60;
    p.image_width = p.image_height = 2048;  // pixels well under 1/4 of the axial speckle size
    // The liver view of the golden images (the issue's), moved off-grid. Arbitrary angles are the next
    // test's: on the 2 mm phantom a tilted beam crosses stair-stepped tissue boundaries whose shadows and
    // echoes change with the sub-voxel position, which is the voxelised body, not the speckle.
    ProbePlacement at{.position_mm = {250, -70 + 3 * jitter(rng), 1150 + 3 * jitter(rng)},
                      .beam = {-1, 0, 0}, .lateral = {0, 0, 1}};
    auto snapped = snap_to_skin(*phantom, at);
    REQUIRE(snapped.ok());
    at = *snapped;
    const UltrasoundFrame a = require_scan(scanner, p, at);
    const std::vector<double> amp_a = amplitude(a, p);
    const double mm_per_px = a.fan.mm_per_px;
    const std::vector<uint32_t> liver = interior(a, kLiver, int(std::ceil(2.5 / mm_per_px)), 0, a.height);
    REQUIRE(liver.size() > 20000);
    const uint32_t y_lo = liver.front() / a.width, y_hi = liver.back() / a.width + 1;
    std::vector<std::vector<uint32_t>> bands(3);
    for (uint32_t px : liver) bands[std::min<uint32_t>(2, (px / a.width - y_lo) * 3 / (y_hi - y_lo))].push_back(px);
    for (const auto& band : bands) REQUIRE(band.size() >= 5000);
    for (const int axis : {0, 1}) {  // 0: along the lateral axis (image x), 1: along the beam (image y)
      for (const double d : {0.1, 0.25, 0.5}) {
        const double delta = d * (1.0 + 0.1 * jitter(rng));  // not a round number of anything
        const std::vector<MoveNcc> r = after_move(scanner, p, at, delta, axis, amp_a, a, bands);
        for (size_t band = 0; band < r.size(); ++band) {
          INFO(to_string(type) << (axis == 0 ? " lateral" : " axial") << " move " << delta << " mm, depth band " << band
                               << " (" << bands[band].size() << " px): NCC aligned " << r[band].aligned << ", unaligned "
                               << r[band].unaligned);
          CHECK(r[band].aligned >= (d <= 0.25 ? 0.9 : 0.8));
        }
      }
    }
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

// The probe's face and beam tilted off the block's (and the lattice's) axes, its face crossing the tissue
// surface: lines that start in gel and lines that start in tissue must both keep their speckle.
TEST_CASE("in homogeneous tissue, probe tilted off the lattice axes: in-plane moves keep the speckle (NCC after alignment >= 0.9)", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, soft_block(40, 25)));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  ProbeDesc p = linear_probe(30, 256, 40, 1024, 6.0);
  p.image_width = p.image_height = 1536;
  ProbePlacement at{.position_mm = {0.31 * jitter(rng), 0.27 * jitter(rng), kTopMm + 0.5},
                    .beam = unit({(0.11 + 0.05 * jitter(rng)), (0.2 + 0.05 * jitter(rng)), -1}),
                    .lateral = unit({1, (0.3 + 0.1 * jitter(rng)), 0.1})};
  const UltrasoundFrame a = require_scan(scanner, p, at);
  const std::vector<double> amp_a = amplitude(a, p);
  std::vector<uint32_t> region;
  for (uint32_t y = a.height / 5; y < a.height * 4 / 5; ++y)
    for (uint32_t x = a.width / 5; x < a.width * 4 / 5; ++x) region.push_back(y * a.width + x);
  for (const int axis : {0, 1})
    for (const double d : {0.1, 0.25, 0.5}) {
      const double delta = d * (1.0 + 0.1 * jitter(rng));
      const MoveNcc r = after_move(scanner, p, at, delta, axis, amp_a, a, {region})[0];
      INFO((axis == 0 ? "lateral" : "axial") << " move " << delta << " mm: NCC aligned " << r.aligned << ", unaligned " << r.unaligned);
      CHECK(r.aligned >= (d <= 0.25 ? 0.9 : 0.8));
    }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("an elevational move decorrelates the speckle as the slice predicts: >= 0.95 at 0.1 mm, 0.5 at half the slice thickness (+-30 %), <= 0.3 at twice it", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, soft_block(30, 12)));
  ProbeDesc p = linear_probe(40, 256, 40, 1024, 6.0);
  p.slice_thickness_mm = 2.2;
  const double y0 = 0.0371;  // off every grid
  auto at = [&](double dy) {
    ProbePlacement q = top_placement(0.0);
    q.position_mm.y = y0 + dy;
    return q;
  };
  const UltrasoundFrame base = require_scan(scanner, p, at(0.0));
  const uint32_t l0 = 20, count = p.lines - 40, s0 = sample_at(p, 6), s1 = sample_at(p, 34);
  const std::vector<double> ref = envelope_block(base, l0, count, s0, s1);
  auto ncc_at = [&](double dy) { return ncc(ref, envelope_block(require_scan(scanner, p, at(dy)), l0, count, s0, s1)); };
  const double near = ncc_at(0.1);
  const double half_t = 0.5 * p.slice_thickness_mm;
  std::vector<std::pair<double, double>> curve;
  for (const double f : {0.5, 0.75, 1.0, 1.25, 1.5}) curve.push_back({f * half_t, ncc_at(f * half_t)});
  const double far = ncc_at(2.0 * p.slice_thickness_mm);
  double crossing = -1;
  for (size_t i = 0; i + 1 < curve.size(); ++i)
    if (curve[i].second >= 0.5 && curve[i + 1].second < 0.5)
      crossing = curve[i].first + (curve[i].second - 0.5) / (curve[i].second - curve[i + 1].second) * (curve[i + 1].first - curve[i].first);
  INFO("NCC at 0.1 mm " << near << "; at 0.5..1.5 x T/2: " << curve[0].second << ' ' << curve[1].second << ' '
                        << curve[2].second << ' ' << curve[3].second << ' ' << curve[4].second << "; crossing 0.5 at "
                        << crossing << " mm (T/2 = " << half_t << "); at 2 T " << far);
  CHECK(near >= 0.95);
  CHECK(crossing >= 0.7 * half_t);
  CHECK(crossing <= 1.3 * half_t);
  CHECK(far <= 0.3);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("the speckle has the PSF's size: intensity autocorrelation FWHM = the beam's lateral FWHM and the pulse's axial FWHM (within 25 %), for a narrow and a wide bandwidth", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, soft_block(30, 10)));
  double axial[2] = {0, 0};
  const double bandwidths[2] = {0.4, 0.8};
  for (int k = 0; k < 2; ++k) {
    ProbeDesc p = linear_probe(40, 384, 40, 1024, 6.0);
    p.focal_depth_mm = 20;
    p.bandwidth = bandwidths[k];
    const UltrasoundFrame f = require_scan(scanner, p, top_placement(0.013));
    const double spacing = p.width_mm / (p.lines - 1), dz = p.depth_mm / p.samples;
    const uint32_t s0 = sample_at(p, 17), s1 = sample_at(p, 23);
    const double lateral_fwhm = 2.0 * half_lag(f, 30, p.lines - 31, s0, s1, true) * spacing;
    axial[k] = 2.0 * half_lag(f, 30, p.lines - 31, s0, s1, false) * dz;
    // Theory, not the model's code: the two-way beam FWHM at the focus of a uniformly weighted aperture,
    // 0.886 lambda F / A (sinc^2's -6 dB width); a Gaussian pulse whose
    // pulse-echo spectrum is B f0 wide at -6 dB has the envelope FWHM 2 sqrt(2 ln 2) c / (4 pi sigma_f),
    // sigma_f = B f0 / (2 sqrt(2 ln 2)), i.e. 4 ln 2 lambda / (2 pi B); intensity autocorrelation of fully
    // developed speckle = |PSF|^2's autocorrelation: the same FWHM as the amplitude PSF.
    const double lambda = 1.540 / p.frequency_mhz;
    const double beam_fwhm = 0.886 * lambda * p.focal_depth_mm / p.aperture_mm;
    const double pulse_fwhm = 4.0 * std::log(2.0) * lambda / (2.0 * 3.14159265358979 * p.bandwidth);
    INFO("bandwidth " << p.bandwidth << ": lateral speckle FWHM " << lateral_fwhm << " mm vs beam " << beam_fwhm
                      << " mm; axial " << axial[k] << " mm vs pulse " << pulse_fwhm << " mm");
    CHECK(std::abs(lateral_fwhm / beam_fwhm - 1.0) <= 0.25);
    CHECK(std::abs(axial[k] / pulse_fwhm - 1.0) <= 0.25);
  }
  // Twice the bandwidth, half the axial speckle (within 25 %).
  CHECK(std::abs(axial[0] / axial[1] / 2.0 - 1.0) <= 0.25);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}
