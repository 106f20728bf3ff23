// The output image: the fan mask agrees with the fan geometry the JSON reports, the label image shows the
// tissue at each pixel, and golden images of the phantom for each probe type.
//
// Golden images (tests/ultrasound/golden/*.png, 256 x 256) are regenerated with
//   SONOVOX_UPDATE_GOLDEN=1 build-us/tests/ultrasound/test_ultrasound "golden images*"
// Tolerance: mean absolute difference <= 1.5 gray levels and <= 1 % of pixels off by more than 32 (lavapipe
// on other CPUs may round transcendental functions differently). A failure writes actual, expected and
// difference images to <build>/test-output/ultrasound/.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <catch2/catch_test_macros.hpp>

#include "gpu_test_util.h"
#include "sonovox/volume/phantom.h"
#include "sonovox/volume/png_stack.h"
#include "us_test_util.h"

using namespace sonovox;
using namespace sonovox::test;

namespace {

// Inside the fan per the reported geometry (what a reader of `scan --json` would compute).
bool inside_fan(const ProbeDesc& p, const FanGeometry& g, double x, double y) {
  if (p.type == ProbeType::Linear) return x >= g.x_px[0] && x <= g.x_px[1] && y >= g.y_px[0] && y <= g.y_px[1];
  const double dx = x - g.apex_px[0], dy = y - g.apex_px[1];
  const double r = std::sqrt(dx * dx + dy * dy);
  const double a = std::atan2(dx, dy) * 180.0 / 3.14159265358979;
  return r >= g.radius_px[0] && r <= g.radius_px[1] && a >= g.angle_deg[0] && a <= g.angle_deg[1];
}

ProbeDesc small_probe(ProbeType type) {
  ProbeDesc p = probe_preset(type);
  p.lines = 128;
  p.samples = 512;
  p.image_width = 256;
  p.image_height = 256;
  return p;
}

}  // namespace

TEST_CASE("the fan mask, image and label image agree with the reported fan geometry for every probe type", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  const TissueRow soft{1, "Soft", 1540, 1060, 0.3, 1.0, 1.0};
  const TissueRow ball{3, "Ball", 1540, 1000, 0.3, 0.2, 0.2};
  auto label = [](double x, double y, double depth) -> uint8_t {
    return x * x + y * y + (depth - 40) * (depth - 40) < 225 ? 3 : 1;
  };
  const LabelVolume body = make_block(80, 10, 1.0, label, make_table({soft, ball}));
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, body));
  for (ProbeType type : {ProbeType::Convex, ProbeType::Linear, ProbeType::Phased}) {
    ProbeDesc p = small_probe(type);
    p.depth_mm = 80;
    p.image_width = 300;  // not square: the fit and centring are checked too
    const UltrasoundFrame f = require_scan(scanner, p, top_placement());
    size_t mismatch = 0, inside = 0, label_ok = 0, dark_outside = 0, outside = 0;
    for (uint32_t y = 0; y < f.height; ++y) {
      for (uint32_t x = 0; x < f.width; ++x) {
        const size_t i = size_t(y) * f.width + x;
        const bool in = inside_fan(p, f.fan, x, y);
        mismatch += in != (f.mask[i] == 255);
        if (!f.mask[i]) {
          ++outside;
          dark_outside += f.image[i] == 0 && f.labels[i] == 0;
          continue;
        }
        ++inside;
        // The pixel's point in the imaging plane (u lateral = world x, v depth = -z from the face).
        const double u = f.fan.u0_mm + x * f.fan.mm_per_px, v = f.fan.v0_mm + y * f.fan.mm_per_px;
        label_ok += f.labels[i] == body.label_at_world({u, 0.0, kTopMm - v});
      }
    }
    INFO(to_string(type) << ": " << mismatch << " mask mismatches, " << label_ok << "/" << inside << " labels agree");
    CHECK(inside > f.width * f.height / 5);
    CHECK(mismatch <= f.width * f.height / 200);
    CHECK(dark_outside == outside);
    CHECK(label_ok >= inside * 97 / 100);
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("golden images of the phantom for each probe type", "[vulkan][golden]") {
  auto ctx = gpu::test::make_test_context();
  auto phantom = make_phantom({.voxel_mm = 2.0});
  REQUIRE(phantom.ok());
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, *phantom));
  struct View { const char* name; ProbeType type; ProbePlacement at; double depth_mm; };
  const View views[] = {
      {"convex_liver_kidney", ProbeType::Convex, {.position_mm = {250, -70, 1150}, .beam = {-1, 0, 0}, .lateral = {0, 0, 1}}, 180},
      {"linear_bladder_wall", ProbeType::Linear, {.position_mm = {250, 0, 926}, .beam = {-1, 0, 0}, .lateral = {0, 1, 0}}, 50},
      {"phased_bladder", ProbeType::Phased, {.position_mm = {250, 0, 926}, .beam = {-1, 0, 0}, .lateral = {0, 1, 0}}, 140},
  };
  const bool update = std::getenv("SONOVOX_UPDATE_GOLDEN") != nullptr;
  const std::filesystem::path out_dir = std::filesystem::path(SONOVOX_BUILD_DIR) / "test-output" / "ultrasound";
  for (const View& view : views) {
    ProbeDesc p = small_probe(view.type);
    p.depth_mm = view.depth_mm;
    auto at = snap_to_skin(*phantom, view.at);
    REQUIRE(at.ok());
    const UltrasoundFrame f = require_scan(scanner, p, *at);
    const std::string golden = std::string(SONOVOX_US_GOLDEN_DIR) + "/" + view.name + ".png";
    if (update) {
      REQUIRE(write_png_gray(golden, int(f.width), int(f.height), f.image.data()).ok());
      WARN("updated " << golden);
      continue;
    }
    std::ifstream in(golden, std::ios::binary);
    REQUIRE(in.good());
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto expected = decode_png_slice(bytes.data(), bytes.size(), golden);
    REQUIRE(expected.ok());
    REQUIRE(expected->width == int(f.width));
    REQUIRE(expected->height == int(f.height));
    double sum = 0;
    size_t big = 0;
    std::vector<uint8_t> diff(f.image.size());
    for (size_t i = 0; i < f.image.size(); ++i) {
      const int d = std::abs(int(f.image[i]) - int(expected->pixels[i]));
      diff[i] = uint8_t(std::min(255, d * 4));
      sum += d;
      big += d > 32;
    }
    const double mean = sum / f.image.size();
    const bool pass = mean <= 1.5 && big <= f.image.size() / 100;
    if (!pass) {
      std::filesystem::create_directories(out_dir);
      const std::string base = (out_dir / view.name).string();
      (void)write_png_gray(base + "_actual.png", int(f.width), int(f.height), f.image.data());
      (void)write_png_gray(base + "_expected.png", int(f.width), int(f.height), expected->pixels.data());
      (void)write_png_gray(base + "_diff.png", int(f.width), int(f.height), diff.data());
    }
    INFO(view.name << ": mean |diff| " << mean << ", " << big << " pixels off by > 32; images in " << out_dir.string());
    CHECK(pass);
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}
