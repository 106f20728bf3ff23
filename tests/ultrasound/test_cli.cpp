// `sonovox scan`: bad input gives a clear error, a non-zero exit and no output; a good run writes the
// image, labels and envelope and reports GPU time per stage, every parameter and the fan geometry.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <nlohmann/json.hpp>

#include "test_support.h"

using Catch::Matchers::ContainsSubstring;

namespace {

struct Run {
  int exit_code;
  std::string out, err;
};

Run run_scan(const sonovox::test::ScratchDir& dir, const std::string& args) {
  const std::string out = dir.file("stdout.txt"), err = dir.file("stderr.txt");
  const std::string cmd = std::string(SONOVOX_CLI) + " scan " + args + " > " + out + " 2> " + err;
  const int status = std::system(cmd.c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  Run r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

const std::string kPlace = " --at 250,-70,1150 --beam -1,0,0 --lateral 0,0,1 --snap-to-skin ";

}  // namespace

TEST_CASE("sonovox scan refuses bad input with the reason, a non-zero exit and no output files", "[vulkan][cli]") {
  sonovox::test::ScratchDir dir("us-cli-bad");
  const std::string out = " --out " + dir.file("us.png") + " --labels " + dir.file("l.png") + " --envelope " + dir.file("e.f32");
  struct Case { std::string args, want; };
  const Case cases[] = {
      {"phantom:4 --probe sector" + kPlace + out, "unknown probe type 'sector'"},
      {"phantom:4 --probe convex --depth-mm 0" + kPlace + out, "depth_mm"},
      {"phantom:4 --probe convex --depth-mm -20" + kPlace + out, "depth_mm"},
      {"phantom:4 --probe linear --lines 5000" + kPlace + out, "lines"},
      {"phantom:4 --probe convex --tgc 1,2,3" + kPlace + out, "--tgc"},
      {"phantom:4 --probe convex --at nan,0,0 --beam -1,0,0 --lateral 0,0,1" + out, "--at"},
      {"phantom:4 --probe convex --at 0,0,0 --beam 0,0,0 --lateral 0,0,1" + out, "beam"},
      {"phantom:4 --probe convex --at 250,-70,1150 --beam 0,0,1 --lateral 0,0,1" + out, "parallel"},
      {"phantom:4 --probe convex --mapping nearest" + kPlace + out, "unknown mapping 'nearest'"},
      {"phantom:4 --probe convex --rig missing-rig.gltf --pose rest" + kPlace + out, "missing-rig.gltf"},
      {"phantom:4 --probe convex --pose no_such_pose" + kPlace + out, "no_such_pose"},
      {"phantom:4 --probe convex --breath nan" + kPlace + out, "--breath"},
      {"phantom:4 --probe convex --at 5000,0,0 --beam 1,0,0 --lateral 0,0,1 --snap-to-skin" + out, "skin"},
  };
  for (const Case& c : cases) {
    const Run r = run_scan(dir, c.args);
    INFO(c.args << "\n-> exit " << r.exit_code << ", stderr: " << r.err);
    CHECK(r.exit_code != 0);
    CHECK_THAT(r.err, ContainsSubstring(c.want));
    CHECK(dir.entries().empty());
  }
}

TEST_CASE("sonovox scan --json reports stages, parameters and the fan; writes image, labels, envelope", "[vulkan][cli]") {
  sonovox::test::ScratchDir dir("us-cli-good");
  const Run r = run_scan(dir, "phantom:4 --probe convex --lines 96 --samples 400 --depth-mm 150 --gain-db 3 "
                              "--dynamic-range-db 55 --seed 7 --image 200,160" + kPlace + "--out " + dir.file("us.png") +
                              " --labels " + dir.file("labels.png") + " --mask " + dir.file("mask.png") + " --envelope " +
                              dir.file("env.f32") + " --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* stage : {"points", "mapping", "sample", "line", "axial", "lateral", "scan_convert"}) {
    INFO(stage);
    CHECK(j["gpu_ms"][stage].get<double>() >= 0.0);
  }
  CHECK(j["parameters"]["dynamic_range_db"] == 55.0);
  CHECK(j["parameters"]["depth_mm"] == 150.0);
  CHECK(j["parameters"]["gain_db"] == 3.0);
  CHECK(j["parameters"]["seed"] == 7);
  CHECK(j["parameters"]["tgc_db"].size() == 8);
  CHECK(j["fan"]["apex_px"].size() == 2);
  CHECK(j["fan"]["angle_deg"][0] == -30.0);
  CHECK(j["fan"]["radius_px"][1].get<double>() > j["fan"]["radius_px"][0].get<double>());
  CHECK(j["envelope"]["shape"] == nlohmann::json::array({96, 400}));
  CHECK(std::filesystem::file_size(dir.file("env.f32")) == 96u * 400u * 4u);
  CHECK(std::filesystem::exists(dir.file("us.png")));
  CHECK(std::filesystem::exists(dir.file("labels.png")));
  CHECK(std::filesystem::exists(dir.file("mask.png")));
  CHECK(j["outputs"]["mask"] == dir.file("mask.png"));
  CHECK(dir.entries().size() == 4);  // no temporaries left
}
