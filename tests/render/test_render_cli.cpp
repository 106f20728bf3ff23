// `sonovox render` with a rig: the posed skin is drawn (the JSON's posed bounding box widens when the arms
// are raised, the image differs from the rest pose), the probe snaps to the posed skin and the fan is
// scanned through the rig's mapping; bad rig options fail with the reason and write nothing.
#include <filesystem>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <nlohmann/json.hpp>

#include "render_test_util.h"
#include "run_command.h"
#include "test_support.h"

using Catch::Matchers::ContainsSubstring;
using namespace sonovox;
using namespace sonovox::test;

namespace {

nlohmann::json json_of(const std::string& out) {
  const auto start = out.find('{');
  REQUIRE(start != std::string::npos);
  return nlohmann::json::parse(out.substr(start));
}

}  // namespace

TEST_CASE("sonovox render --rig --pose draws the posed body with the probe on its skin", "[vulkan][cli][rig]") {
  ScratchDir dir("render_cli_posed");
  const std::string common = " --skin-triangles 20000 --size 160,120 --probe convex --at 250,-40,1080 "
                             "--beam -1,0,0 --lateral 0,0,1 --snap-to-skin --depth-mm 120 --json ";
  const CommandResult rest = run_command(cli() + " render phantom:4" + common + "--out " + dir.file("rest.png") + " 2>/dev/null");
  INFO(rest.out);
  REQUIRE(rest.exit_code == 0);
  const CommandResult posed = run_command(cli() + " render phantom:4 --pose arms_raised_90 --breath 0.5 --mapping sphere" +
                                          common + "--out " + dir.file("posed.png") + " 2>/dev/null");
  INFO(posed.out);
  REQUIRE(posed.exit_code == 0);
  const nlohmann::json jr = json_of(rest.out), jp = json_of(posed.out);
  CHECK(jp["rig"] == "phantom");
  CHECK(jp["pose"] == "arms_raised_90");
  CHECK(jp["mapping"] == "sphere");
  CHECK(!jr.contains("rig"));
  const double posed_width = double(jp["posed_bbox_mm"][1][1]) - double(jp["posed_bbox_mm"][0][1]);
  CHECK(posed_width > 1000.0);  // arms out sideways: wider than the ~520 mm of the rest pose
  // Snapped to the posed (breathing) skin: still on the abdomen, near where the rest-pose snap put it.
  const double dx = double(jp["probe"]["position_mm"][0]) - double(jr["probe"]["position_mm"][0]);
  CHECK(std::abs(dx) < 40.0);
  render::RgbImage a, b;
  REQUIRE(read_png_rgb(dir.file("rest.png"), a));
  REQUIRE(read_png_rgb(dir.file("posed.png"), b));
  REQUIRE(a.width == b.width);
  CHECK(diff_images(a, b, 24, nullptr).frac_big > 0.02);
}

TEST_CASE("sonovox render refuses bad rig options and writes nothing", "[cli][rig]") {
  ScratchDir dir("render_cli_bad_rig");
  const std::string out = dir.file("view.png");
  struct Case {
    std::string args, message;
    int code;
  };
  const Case cases[] = {
      {"phantom:8 --pose no_such_pose", "no_such_pose", 3},
      {"phantom:8 --mapping cubes", "--mapping", 2},
      {"phantom:8 --rig " + dir.file("none.gltf"), "none.gltf", 3},
      {"phantom:8 --pose " + dir.file("missing.json"), "missing.json", 3},
  };
  for (const Case& c : cases) {
    const CommandResult r = run_command(cli() + " render " + c.args + " --size 64,48 --out " + out + " 2>&1");
    INFO(c.args << "\n" << r.out);
    CHECK(r.exit_code == c.code);
    CHECK_THAT(r.out, ContainsSubstring(c.message));
    CHECK_FALSE(std::filesystem::exists(out));
  }
}
