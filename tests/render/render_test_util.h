#pragma once
// Golden-image comparison for the render tests: RGB PNGs read with libpng's simplified API, a stated
// tolerance, and actual / expected / difference images written to <build>/test-output/render/ on failure.
#include <png.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <catch2/catch_test_macros.hpp>

#include "sonovox/render/renderer.h"

namespace sonovox::test {

inline bool read_png_rgb(const std::string& path, render::RgbImage& out) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str())) return false;
  img.format = PNG_FORMAT_RGB;
  out.width = img.width;
  out.height = img.height;
  out.rgb.resize(PNG_IMAGE_SIZE(img));
  const bool ok = png_image_finish_read(&img, nullptr, out.rgb.data(), 0, nullptr) != 0;
  png_image_free(&img);
  return ok;
}

struct ImageDiff {
  double mean_abs = 0.0;       // over all channels, gray levels
  double frac_big = 0.0;       // fraction of pixels with a channel off by more than `big`
};

inline ImageDiff diff_images(const render::RgbImage& a, const render::RgbImage& b, int big, render::RgbImage* diff) {
  ImageDiff d;
  if (diff) *diff = {a.width, a.height, std::vector<uint8_t>(a.rgb.size())};
  size_t big_px = 0;
  double sum = 0;
  for (size_t p = 0; p < size_t(a.width) * a.height; ++p) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int e = std::abs(int(a.rgb[3 * p + c]) - int(b.rgb[3 * p + c]));
      sum += e;
      worst = std::max(worst, e);
      if (diff) diff->rgb[3 * p + c] = uint8_t(std::min(255, e * 4));
    }
    big_px += worst > big;
  }
  d.mean_abs = sum / double(a.rgb.size());
  d.frac_big = double(big_px) / double(size_t(a.width) * a.height);
  return d;
}

// Compares `actual` with golden `name`.png (or rewrites it when SONOVOX_UPDATE_GOLDEN is set).
// Tolerance: mean |difference| <= 2 gray levels over all channels and <= 1 % of pixels with a channel off
// by more than 48 (lavapipe's rasteriser is deterministic; other CPUs / LLVM versions may round the
// lighting's transcendental functions and MSAA coverage differently).
inline void check_golden(const std::string& name, const render::RgbImage& actual) {
  const std::string golden = std::string(SONOVOX_RENDER_GOLDEN_DIR) + "/" + name + ".png";
  if (std::getenv("SONOVOX_UPDATE_GOLDEN") != nullptr) {
    REQUIRE(render::write_png(golden, actual).ok());
    WARN("updated " << golden);
    return;
  }
  render::RgbImage expected;
  REQUIRE(read_png_rgb(golden, expected));
  REQUIRE(expected.width == actual.width);
  REQUIRE(expected.height == actual.height);
  render::RgbImage diff;
  const ImageDiff d = diff_images(actual, expected, 48, &diff);
  const bool pass = d.mean_abs <= 2.0 && d.frac_big <= 0.01;
  const std::filesystem::path out_dir = std::filesystem::path(SONOVOX_BUILD_DIR) / "test-output" / "render";
  if (!pass) {
    std::filesystem::create_directories(out_dir);
    const std::string base = (out_dir / name).string();
    (void)render::write_png(base + "_actual.png", actual);
    (void)render::write_png(base + "_expected.png", expected);
    (void)render::write_png(base + "_diff.png", diff);
  }
  INFO(name << ": mean |diff| " << d.mean_abs << ", " << 100.0 * d.frac_big << " % pixels off by > 48; images in "
            << out_dir.string());
  CHECK(pass);
}

}  // namespace sonovox::test
