// The real AustinMan stacks from ../shared: exact voxel counts per label, through the library and the CLI.
#include <array>
#include <fstream>
#include <map>
#include <sstream>

#include <catch2/catch_test_macros.hpp>
#include <nlohmann/json.hpp>

#include "sonovox/volume/png_stack.h"
#include "sonovox/volume/vdb_io.h"
#include "run_command.h"
#include "test_support.h"

using namespace sonovox;

namespace {

// gray -> voxels_1mm from tissues.tsv (the data set's own count, made independently of our loader).
std::map<int, uint64_t> expected_counts(const std::string& shared) {
  std::ifstream f(shared + "/austinman/tissues.tsv");
  REQUIRE(f.good());
  std::string line;
  std::getline(f, line);
  std::map<int, uint64_t> m;
  while (std::getline(f, line)) {
    std::istringstream ls(line);
    int gray = 0;
    std::string name;
    uint64_t n = 0;
    ls >> gray >> name >> n;
    if (gray != 0) m[gray] = n;
  }
  return m;
}

std::string run(const std::string& cmd, int* status) {
  auto r = test::run_command(cmd);
  *status = r.exit_code;
  return r.out;
}

void check_info_json(const nlohmann::json& j, const std::map<int, uint64_t>& want) {
  CHECK(j["active_voxels"].get<uint64_t>() == 104673587ull);
  std::map<int, uint64_t> got;
  for (auto& [k, v] : j["labels"].items()) got[std::stoi(k)] = v.get<uint64_t>();
  CHECK(got == want);
  CHECK(j["voxel_mm"].get<double>() == 1.0);
  CHECK(j["dims"][2].get<int>() <= 1877);
}

}  // namespace

TEST_CASE("AustinMan 1 mm: exact per-label voxel counts; info --json and convert -> info agree") {
  SVX_REQUIRE_AUSTINMAN(folder, "1mm");
  const auto want = expected_counts(test::shared_dir());
  int status = 0;
  const std::string out = run(std::string(SONOVOX_CLI) + " info " + folder + " --json", &status);
  REQUIRE(status == 0);
  const auto j = nlohmann::json::parse(out);
  check_info_json(j, want);
  CHECK(j["origin_mm"] == nlohmann::json::array({0.0, 0.0, 0.0}));

  test::ScratchDir dir("austinman_convert");
  const std::string vdb = dir.file("austinman_1mm.vdb");
  REQUIRE(run(std::string(SONOVOX_CLI) + " convert " + folder + " " + vdb + " 2>&1", &status).size() > 0);
  REQUIRE(status == 0);
  const std::string out2 = run(std::string(SONOVOX_CLI) + " info " + vdb + " --json", &status);
  REQUIRE(status == 0);
  const auto j2 = nlohmann::json::parse(out2);
  check_info_json(j2, want);
  CHECK(j2["dims"] == j["dims"]);
  CHECK(j2["bbox_mm"] == j["bbox_mm"]);
}

TEST_CASE("AustinMan 8 mm and 2 mm: frames follow the file numbers") {
  SVX_REQUIRE_AUSTINMAN(f8, "8mm");
  auto v8 = load_png_stack({f8});
  REQUIRE(v8.ok());
  CHECK(v8->voxel_mm() == 8.0);
  CHECK(v8->origin_mm() == glm::dvec3(0, 0, -3));  // lowest slice is file -003
  SVX_REQUIRE_AUSTINMAN(f2, "2mm");
  auto v2 = load_png_stack({f2});
  REQUIRE(v2.ok());
  CHECK(v2->voxel_mm() == 2.0);
  CHECK(v2->origin_mm() == glm::dvec3(0, 0, 1));  // lowest slice is file 0001
  // The body stands along +z: the head (brain labels) is high, the feet (no brain) low.
  const auto bb = v2->active_bbox();
  CHECK(bb.dims().z > 800);
}
