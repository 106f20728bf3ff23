// The simulator window under Xvfb, driven by a replay file: screenshots before and after a scripted probe
// slide + fan show the B-mode panel with a fan image in it, and the image changes when the probe moves;
// a second replay switches breathing on (B), then a pose preset and the mapping mode, and the B-mode
// panel changes with the breath and with the pose. Validation is on: any message fails (exit 8).
#include <cstdlib>
#include <fstream>

#include <catch2/catch_test_macros.hpp>

#include "render_test_util.h"
#include "run_command.h"
#include "test_support.h"

using namespace sonovox;
using namespace sonovox::test;

namespace {

// Skips (visibly) without xvfb-run; fails in CI, where scripts/setup installs it.
void require_xvfb() {
  if (run_command("command -v xvfb-run >/dev/null 2>&1").exit_code != 0) {
    if (in_ci()) FAIL("CI=true but xvfb-run is missing (scripts/setup installs xvfb)");
    SKIP("xvfb-run not installed (apt-get install xvfb): skipping the window test");
  }
}

// Lit pixels (any channel > 20) of the B-mode panel: the right min(W/3, H/2) pixels, top half
// (sim_app.cpp's layout), of a 640 x 400 screenshot.
size_t bmode_panel_lit(const render::RgbImage& img) {
  const uint32_t pw = std::min(640u / 3, 400u / 2), x0 = 640 - pw;
  size_t lit = 0;
  for (uint32_t y = 0; y < 200; ++y)
    for (uint32_t x = x0; x < 640; ++x) lit += img.rgb[3 * (size_t(y) * 640 + x)] > 20;
  return lit;
}

}  // namespace

TEST_CASE("sonovox sim under Xvfb: the B-mode fan is shown and changes when the probe moves", "[vulkan][window]") {
  require_xvfb();
  ScratchDir dir("render_sim_window");
  const std::string replay = dir.file("replay.txt");
  {
    std::ofstream f(replay);
    f << "# slide along the lateral axis, then fan out of plane\n"
         "2 screenshot " << dir.file("before.png") << "\n"
         "3 key_down D\n15 key_up D\n15 key_down T\n21 key_up T\n"
         "23 screenshot " << dir.file("after.png") << "\n24 quit\n";
  }
  const std::string cmd = "SONOVOX_VALIDATION=1 xvfb-run -a -s '-screen 0 1024x768x24' " + cli() +
                          " sim phantom --no-tissues --size 640,400 --msaa 1 --replay " + replay + " 2>&1";
  const CommandResult r = run_command(cmd);
  INFO(cmd << "\n" << r.out);
  REQUIRE(r.exit_code == 0);  // exit 8 would mean validation messages
  render::RgbImage before, after;
  REQUIRE(read_png_rgb(dir.file("before.png"), before));
  REQUIRE(read_png_rgb(dir.file("after.png"), after));
  REQUIRE(before.width == 640);
  REQUIRE(before.height == 400);
  // The B-mode panel: the right min(W/3, H/2) pixels, top half (sim_app.cpp's layout).
  const uint32_t pw = std::min(640u / 3, 400u / 2), x0 = 640 - pw;
  size_t lit_before = 0, lit_after = 0, changed = 0, total = 0;
  for (uint32_t y = 0; y < 200; ++y) {
    for (uint32_t x = x0; x < 640; ++x) {
      const size_t i = 3 * (size_t(y) * 640 + x);
      lit_before += before.rgb[i] > 20;
      lit_after += after.rgb[i] > 20;
      changed += std::abs(int(before.rgb[i]) - int(after.rgb[i])) > 24;
      ++total;
      // Gray B-mode image: the three channels agree.
      CHECK(std::abs(int(before.rgb[i]) - int(before.rgb[i + 1])) <= 1);
    }
  }
  INFO("panel " << total << " px: lit before " << lit_before << ", after " << lit_after << ", changed " << changed);
  CHECK(lit_before > total / 5);  // the fan fills a good part of its panel
  CHECK(lit_after > total / 5);
  CHECK(changed > total / 20);    // and the image changed with the probe
}

namespace {

struct PanelDiff {
  size_t lit_a = 0, lit_b = 0, changed = 0, total = 0;
};
// The B-mode panel (right min(W/3, H/2) pixels, top half: sim_app.cpp's layout) of two 640 x 400 shots.
PanelDiff bmode_panel_diff(const render::RgbImage& a, const render::RgbImage& b) {
  PanelDiff d;
  const uint32_t pw = std::min(640u / 3, 400u / 2), x0 = 640 - pw;
  for (uint32_t y = 0; y < 200; ++y) {
    for (uint32_t x = x0; x < 640; ++x) {
      const size_t i = 3 * (size_t(y) * 640 + x);
      d.lit_a += a.rgb[i] > 20;
      d.lit_b += b.rgb[i] > 20;
      d.changed += std::abs(int(a.rgb[i]) - int(b.rgb[i])) > 24;
      ++d.total;
    }
  }
  return d;
}

}  // namespace

TEST_CASE("sonovox sim under Xvfb: breathing and a pose preset change the B-mode image", "[vulkan][window][rig]") {
  require_xvfb();
  ScratchDir dir("render_sim_window_rig");
  const std::string replay = dir.file("replay.txt");
  {
    // Breathing period 0.4 s at 1/30 s per replayed frame: 6 frames after B is half a cycle (full breath).
    std::ofstream f(replay);
    f << "2 screenshot " << dir.file("rest.png") << "\n"
         "3 breath_period 0.4\n3 key B\n"
         "9 screenshot " << dir.file("inhaled.png") << "\n"
         "10 key B\n10 pose torso_twist_30\n"
         "14 screenshot " << dir.file("twisted.png") << "\n"
         "15 mapping sphere\n"
         "18 screenshot " << dir.file("sphere.png") << "\n19 quit\n";
  }
  const std::string cmd = "SONOVOX_VALIDATION=1 xvfb-run -a -s '-screen 0 1024x768x24' " + cli() +
                          " sim phantom --no-tissues --size 640,400 --msaa 1 --replay " + replay + " 2>&1";
  const CommandResult r = run_command(cmd);
  INFO(cmd << "\n" << r.out);
  REQUIRE(r.exit_code == 0);  // exit 8 would mean validation messages
  render::RgbImage rest, inhaled, twisted, sphere;
  REQUIRE(read_png_rgb(dir.file("rest.png"), rest));
  REQUIRE(read_png_rgb(dir.file("inhaled.png"), inhaled));
  REQUIRE(read_png_rgb(dir.file("twisted.png"), twisted));
  REQUIRE(read_png_rgb(dir.file("sphere.png"), sphere));
  const PanelDiff breath = bmode_panel_diff(rest, inhaled), pose = bmode_panel_diff(inhaled, twisted);
  const PanelDiff mapping = bmode_panel_diff(twisted, sphere);
  INFO("panel " << breath.total << " px: lit " << breath.lit_a << " / " << breath.lit_b << " / " << pose.lit_b
                << "; changed by the breath " << breath.changed << ", by the pose " << pose.changed
                << ", by the mapping " << mapping.changed);
  CHECK(breath.lit_a > breath.total / 5);  // a fan image in every shot
  CHECK(breath.lit_b > breath.total / 5);
  CHECK(pose.lit_b > pose.total / 5);
  CHECK(mapping.lit_b > mapping.total / 5);
  CHECK(breath.changed > breath.total / 40);  // organs slid under the probe
  CHECK(pose.changed > pose.total / 20);      // the trunk turned under the probe
  CHECK(r.out.find("validation") == std::string::npos);
}

TEST_CASE("sonovox sim under Xvfb: a failed allocation is shown and the window goes on; a lost device ends it "
          "with exit 7", "[vulkan][window][gpu-fault]") {
  require_xvfb();
  ScratchDir dir("render_sim_faults");
  const std::string replay = dir.file("replay.txt");
  std::ofstream(replay) << "4 screenshot " << dir.file("after.png") << "\n5 quit\n";
  // The simulator's own exit status (xvfb-run's may differ when the program fails).
  auto sim = [&](const std::string& fault, const std::string& args) {
    return run_command("SONOVOX_VALIDATION=1 SONOVOX_GPU_FAULT='" + fault +
                       "' timeout 300 xvfb-run -a -s '-screen 0 1024x768x24' sh -c '" + cli() +
                       " sim phantom --no-tissues --size 640,400 --msaa 1 " + args + " 2>&1; echo exit=$?'");
  };
  {
    // The first frame's scan cannot allocate its image: the message is logged (and shown in the window),
    // the next frame allocates again and the fan is back.
    const CommandResult r = sim("alloc-named:us pixels", "--replay " + replay);
    INFO(r.out);
    CHECK(r.out.find("exit=0") != std::string::npos);
    CHECK(r.out.find("frame 0: scan: vkAllocateMemory ('us pixels'") != std::string::npos);
    CHECK(r.out.find("VK_ERROR_OUT_OF_DEVICE_MEMORY") != std::string::npos);
    render::RgbImage after;
    REQUIRE(read_png_rgb(dir.file("after.png"), after));
    CHECK(bmode_panel_lit(after) > size_t(std::min(640u / 3, 400u / 2)) * 200 / 5);
  }
  {
    // The device is lost a few frames in: the scan error is logged, the frame's submission fails, and the
    // simulator exits 7 naming the loss instead of hanging.
    const CommandResult r = sim("submit:25", "--frames 30");
    INFO(r.out);
    CHECK(r.out.find("exit=7") != std::string::npos);
    CHECK(r.out.find("the Vulkan device was lost (VK_ERROR_DEVICE_LOST)") != std::string::npos);
  }
}

TEST_CASE("sonovox sim: the B-mode image is scan-converted at its panel's size unless --scan-image says otherwise",
          "[vulkan][window]") {
  // A bad size is refused before any window opens.
  const CommandResult bad = run_command(cli() + " sim phantom --scan-image 8,8 2>&1");
  INFO(bad.out);
  CHECK(bad.exit_code == 2);
  CHECK(bad.out.find("bad or missing value for --scan-image") != std::string::npos);
  require_xvfb();
  auto bench = [](const std::string& args) {
    return run_command("SONOVOX_VALIDATION=1 timeout 300 xvfb-run -a -s '-screen 0 1024x768x24' sh -c '" + cli() +
                       " sim phantom --no-tissues --size 640,400 --msaa 1 --frames 5 --bench " + args +
                       " 2>/dev/null; echo exit=$?'");
  };
  const CommandResult panel = bench(""), fixed = bench("--scan-image 300,240");
  INFO(panel.out << "\n" << fixed.out);
  CHECK(panel.out.find("exit=0") != std::string::npos);
  CHECK(fixed.out.find("exit=0") != std::string::npos);
  // The B-mode panel of a 640 x 400 window is min(640/3, 400/2) = 200 wide and 400/2 = 200 high.
  auto image = [](const std::string& out) {
    const size_t at = out.find("\"scan_image\"");
    if (at == std::string::npos) return std::string();
    const size_t open = out.find('[', at), close = out.find(']', at);
    std::string v = out.substr(open + 1, close - open - 1);
    std::string compact;
    for (char c : v)
      if (c != ' ' && c != '\n') compact += c;
    return compact;
  };
  CHECK(image(panel.out) == "200,200");
  CHECK(image(fixed.out) == "300,240");
}
