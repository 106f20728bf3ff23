// The `sonovox` command: JSON fields, exit codes, error messages on stderr, nothing half-written.
#include <cmath>
#include <fstream>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <nlohmann/json.hpp>

#include "run_command.h"
#include "sonovox/volume/phantom.h"
#include "sonovox/volume/png_stack.h"
#include "sonovox/volume/slice.h"
#include "test_support.h"

using namespace sonovox;
using Catch::Matchers::ContainsSubstring;
using test::cli;
using test::run_command;

namespace {
// `sonovox ARGS` exits with `code` and says `text` (stdout and stderr together).
void check_refused(const std::string& args, int code, const std::string& text) {
  INFO("sonovox " << args);
  auto r = run_command(cli() + " " + args + " 2>&1");
  CHECK(r.exit_code == code);
  CHECK_THAT(r.out, ContainsSubstring(text));
}
}  // namespace

TEST_CASE("info phantom:8 --json has the documented fields and matches the library") {
  auto r = run_command(cli() + " info phantom:8 --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"dims", "voxel_mm", "active_voxels", "labels", "memory_bytes", "load_seconds", "origin_mm",
                          "bbox_mm"}) {
    INFO(key);
    CHECK(j.contains(key));
  }
  auto v = make_phantom({.voxel_mm = 8.0});
  REQUIRE(v.ok());
  CHECK(j["active_voxels"].get<uint64_t>() == v->active_voxels());
  CHECK(j["voxel_mm"].get<double>() == 8.0);
  uint64_t sum = 0;
  for (auto& [gray, count] : j["labels"].items()) sum += count.get<uint64_t>();
  CHECK(sum == v->active_voxels());
  const auto d = v->active_bbox().dims();
  CHECK(j["dims"] == nlohmann::json::array({d.x, d.y, d.z}));
  // bbox_mm is the outer faces of the active voxels: its extent is dims * voxel size.
  CHECK(j["bbox_mm"][1][2].get<double>() - j["bbox_mm"][0][2].get<double>() == d.z * 8.0);
}

TEST_CASE("bad bodies and arguments exit non-zero with a message on stderr") {
  auto missing = run_command(cli() + " info /no/such/body 2>&1");
  CHECK(missing.exit_code == 3);
  CHECK_THAT(missing.out, ContainsSubstring("/no/such/body") && ContainsSubstring("no such file"));

  check_refused("info phantom:abc", 2, "'abc' is not a number");

  check_refused("info phantom --frobnicate", 2, "unknown option '--frobnicate'");

  check_refused("frobnicate", 2, "unknown command");
}

TEST_CASE("convert refuses a non-.vdb output and leaves nothing in an unwritable place") {
  test::ScratchDir dir("cli_convert");
  auto ext = run_command(cli() + " convert phantom:8 " + dir.file("out.png") + " 2>&1");
  CHECK(ext.exit_code == 2);
  CHECK_THAT(ext.out, ContainsSubstring("must end in .vdb"));
  auto nodir = run_command(cli() + " convert phantom:8 " + dir.file("missing/out.vdb") + " 2>&1");
  CHECK(nodir.exit_code == 4);
  CHECK(dir.entries().empty());
  auto ok = run_command(cli() + " convert phantom:8 " + dir.file("p.vdb") + " 2>&1");
  CHECK(ok.exit_code == 0);
  auto info = run_command(cli() + " info " + dir.file("p.vdb") + " --json");
  REQUIRE(info.exit_code == 0);
  auto direct = run_command(cli() + " info phantom:8 --json");
  REQUIRE(direct.exit_code == 0);
  const auto a = nlohmann::json::parse(info.out), b = nlohmann::json::parse(direct.out);
  CHECK(a["labels"] == b["labels"]);
  CHECK(a["bbox_mm"] == b["bbox_mm"]);
  CHECK(dir.entries() == std::vector<std::string>{"p.vdb"});
}

TEST_CASE("slice writes the exact label at each pixel centre") {
  test::ScratchDir dir("cli_slice");
  const std::string out = dir.file("labels.png"), color = dir.file("color.png");
  auto r = run_command(cli() + " slice phantom:4 --origin 0,0,1000 --normal 0,0.3,-1 --up 1,0,0 --size 90,70 "
                       "--pixel-mm 3 --out " + out + " --color " + color + " 2>&1");
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  std::ifstream f(out, std::ios::binary);
  const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(f), {}};
  auto png = decode_png_slice(bytes.data(), bytes.size(), out);
  REQUIRE(png.ok());
  auto v = make_phantom({.voxel_mm = 4.0});
  REQUIRE(v.ok());
  SliceDesc d{{0, 0, 1000}, {0, 0.3, -1}, {1, 0, 0}, 90, 70, 3.0};
  auto img = sample_slice(*v, d);
  REQUIRE(img.ok());
  CHECK(png->width == 90);
  CHECK(png->height == 70);
  CHECK(png->pixels == img->labels);
  size_t body = 0;
  for (uint8_t l : img->labels) body += l != 0;
  CHECK(body > img->labels.size() / 4);  // the plane cuts through the trunk

  auto bad = run_command(cli() + " slice phantom:8 --normal 0,0,1 --up 0,0,2 --out " + dir.file("x.png") + " 2>&1");
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.out, ContainsSubstring("parallel"));
  auto nan = run_command(cli() + " slice phantom:8 --origin 0,nan,0 --out " + dir.file("x.png") + " 2>&1");
  CHECK(nan.exit_code == 2);
  CHECK_THAT(nan.out, ContainsSubstring("--origin"));
}

TEST_CASE("info --gpu reports the device and driver") {
  auto r = run_command(cli() + " info --gpu --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK_FALSE(j["selected"]["name"].get<std::string>().empty());
  CHECK(j["selected"].contains("driver_name"));
  CHECK(j["devices"].size() >= 1);
}

TEST_CASE("landmarks: the kidneys as two pieces in JSON; a bad tissue or pair exits 2 naming it") {
  auto r = run_command(cli() + " landmarks phantom:4 --tissue Kidney --interface Liver:Kidney --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["tissues"].size() == 1);
  const auto& pieces = j["tissues"][0]["components"];
  REQUIRE(pieces.size() == 2);
  // One kidney on each side of the midline (+y is the body's left).
  CHECK(pieces[0]["centroid_mm"][1].get<double>() * pieces[1]["centroid_mm"][1].get<double>() < 0.0);
  REQUIRE(j["interfaces"].size() == 1);
  CHECK(j["interfaces"][0]["area_mm2"].get<double>() > 0.0);
  check_refused("landmarks phantom:8 --tissue Kidny", 2, "--tissue 'Kidny'");
  check_refused("landmarks phantom:8 --interface LiverKidney", 2, "--interface 'LiverKidney'");
}

TEST_CASE("exercise list resolves every shipped view on the phantom; score reports the components; bad input exits non-zero") {
  auto r = run_command(cli() + " exercise list phantom:4 --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["exercises"].size() >= 10);
  for (const auto& e : j["exercises"]) {
    INFO(e.dump());
    CHECK(e.contains("target"));
  }
  // The right kidney's long axis from the right flank: the ideal plane scores near 100, a 90 degree turn
  // about the beam (the transverse plane) near 0.
  const auto& t = j["exercises"][7];
  REQUIRE(t["id"] == "kidney_right_long");
  const auto c = t["target"]["centre_mm"];
  const std::string at = std::to_string(c[0].get<double>()) + "," + std::to_string(c[1].get<double>() - 150.0) + "," +
                         std::to_string(c[2].get<double>());
  auto score = [&](const std::string& lateral) {
    auto s = run_command(cli() + " exercise score phantom:4 --exercise kidney_right_long --at " + at +
                         " --beam 0,1,0 --lateral " + lateral + " --snap-to-skin --json");
    REQUIRE(s.exit_code == 0);
    return nlohmann::json::parse(s.out);
  };
  const auto good = score("0,0,-1"), turned = score("1,0,0");
  CHECK(good["components"]["plane_angle_deg"].get<double>() < 30.0);
  CHECK(good["score"].get<double>() > turned["score"].get<double>() + 30.0);
  CHECK(turned["components"]["plane_angle_deg"].get<double>() > 60.0);
  // The turned probe gets hints; the first is the rotation back, about the beam by about 90 degrees.
  REQUIRE(turned["hints"].is_array());
  REQUIRE_FALSE(turned["hints"].empty());
  CHECK(turned["hints"][0]["kind"] == "rotate");
  CHECK(std::abs(std::abs(turned["hints"][0]["amount"].get<double>()) - 90.0) < 30.0);
  CHECK_THAT(turned["hints"][0]["text"].get<std::string>(), ContainsSubstring("rotate the probe"));
  auto unknown = run_command(cli() + " exercise score phantom:8 --exercise no_such --at 0,0,0 --beam 1,0,0 --lateral 0,1,0 2>&1");
  CHECK(unknown.exit_code == 3);  // not found, like a missing body
  CHECK_THAT(unknown.out, ContainsSubstring("no exercise 'no_such'"));
  check_refused("exercise frobnicate", 2, "unknown subcommand 'frobnicate'");
}
