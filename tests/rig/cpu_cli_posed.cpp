// The CLI on a posed body: `sonovox slice --pose/--breath/--mapping` writes the label image of the posed
// body (arms raised: arm tissue beside the shoulders where the rest pose has air), every mapping method
// runs, and bad rig options fail with the reason and no output.
#include <filesystem>
#include <fstream>
#include <iterator>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include "run_command.h"
#include "sonovox/volume/png_stack.h"
#include "test_support.h"

using Catch::Matchers::ContainsSubstring;

namespace {

// A 1-pixel-high row across the body at shoulder height (z = 1405 mm), y from -500 to +500 mm.
const std::string kRow = " --origin 0,0,1405 --normal 1,0,0 --up 0,0,1 --size 250,1 --pixel-mm 4 ";

std::vector<uint8_t> read_gray(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  auto png = sonovox::decode_png_slice(bytes.data(), bytes.size(), path);
  if (!png) FAIL(png.error().message);
  return png->pixels;
}

// Body pixels farther than 300 mm from the midline (beyond the hanging arms' reach).
int far_lateral_body_pixels(const std::vector<uint8_t>& row) {
  int n = 0;
  for (size_t i = 0; i < row.size(); ++i) {
    const double y = (double(i) + 0.5 - 125.0) * 4.0;
    if (std::abs(y) > 300.0 && row[i] != 0) ++n;
  }
  return n;
}

}  // namespace

TEST_CASE("sonovox slice of a posed body shows the raised arms", "[cli][mapping]") {
  sonovox::test::ScratchDir dir("rig-cli-slice");
  using sonovox::test::run_command;
  const auto rest = run_command(sonovox::test::cli() + " slice phantom:4" + kRow + "--out " + dir.file("rest.png") + " 2>&1");
  INFO(rest.out);
  REQUIRE(rest.exit_code == 0);
  CHECK(far_lateral_body_pixels(read_gray(dir.file("rest.png"))) == 0);
  for (const char* mapping : {"inverse", "hull", "sphere"}) {
    const std::string out = dir.file(std::string(mapping) + ".png");
    const auto r = run_command(sonovox::test::cli() + " slice phantom:4 --rig phantom --pose arms_raised_90 --breath 0.5 "
                               "--mapping " + mapping + kRow + "--out " + out + " --color " + dir.file("c.png") + " 2>&1");
    INFO(mapping << ": " << r.out);
    REQUIRE(r.exit_code == 0);
    CHECK(far_lateral_body_pixels(read_gray(out)) >= 20);  // ~2 x 200 mm of arm at 4 mm pixels
  }
}

TEST_CASE("sonovox slice refuses bad rig options with the reason and writes nothing", "[cli][mapping]") {
  sonovox::test::ScratchDir dir("rig-cli-bad");
  const std::string vdb = dir.file("body.vdb");
  REQUIRE(sonovox::test::run_command(sonovox::test::cli() + " convert phantom:8 " + vdb + " 2>&1").exit_code == 0);
  sonovox::test::ScratchDir out_dir("rig-cli-bad-out");
  const std::string out = " --out " + out_dir.file("l.png");
  struct Case {
    std::string args, want;
    int code;
  };
  const Case cases[] = {
      {"phantom:8 --mapping nearest" + kRow + out, "unknown mapping 'nearest'", 2},
      {vdb + " --pose arms_raised_90" + kRow + out, "need --rig", 2},
      {"phantom:8 --rig " + dir.file("none.gltf") + kRow + out, "none.gltf", 3},
      {"phantom:8 --pose not_a_pose" + kRow + out, "not_a_pose", 3},
      {"phantom:8 --breath-model lungs" + kRow + out, "--breath-model", 2},
  };
  for (const Case& c : cases) {
    const auto r = sonovox::test::run_command(sonovox::test::cli() + " slice " + c.args + " 2>&1");
    INFO(c.args << " -> " << r.exit_code << ": " << r.out);
    CHECK(r.exit_code == c.code);
    CHECK_THAT(r.out, ContainsSubstring(c.want));
    CHECK(out_dir.entries().empty());
  }
}
