// `sonovox mesh`: JSON facts, the file it writes, and refusals with a non-zero exit and nothing written.
#include <sys/wait.h>

#include <cstdio>
#include <fstream>

#include <catch2/catch_test_macros.hpp>
#include <nlohmann/json.hpp>

#include "sonovox/mesh/mesh_io.h"
#include "test_support.h"

using namespace sonovox;

namespace {

struct Run {
  int code;
  std::string out;
};

Run run(const std::string& args) {
  const std::string cmd = std::string(SONOVOX_CLI) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p);
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  return {WEXITSTATUS(status), out};
}

}  // namespace

TEST_CASE("sonovox mesh --method mc --skin writes a closed mesh and reports it") {
  test::ScratchDir dir("cli-mesh");
  const Run r = run("mesh phantom:8 --method mc --skin --out " + dir.file("skin.glb") + " --json");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["watertight"] == true);
  CHECK(j["euler_characteristic"].get<int64_t>() % 2 == 0);
  CHECK(j["triangles"].get<uint64_t>() > 1000);
  CHECK(j.contains("gpu_ms"));
  CHECK(j["seconds"].get<double>() > 0);
  auto back = read_glb(dir.file("skin.glb"));
  REQUIRE(back.ok());
  CHECK(back->triangle_count() == j["triangles"].get<uint64_t>());
}

TEST_CASE("sonovox mesh --all reports per-label counts; greedy and cubes agree on area") {
  test::ScratchDir dir("cli-mesh-all");
  const Run g = run("mesh phantom:8 --method greedy --all --out " + dir.file("g.ply") + " --json");
  const Run c = run("mesh phantom:8 --method cubes --all --out " + dir.file("c.ply") + " --json");
  REQUIRE(g.code == 0);
  REQUIRE(c.code == 0);
  const auto jg = nlohmann::json::parse(g.out), jc = nlohmann::json::parse(c.out);
  CHECK(jg["labels"].size() > 3);
  CHECK(std::abs(jg["area_mm2"].get<double>() - jc["area_mm2"].get<double>()) < 1e-6 * jc["area_mm2"].get<double>());
  CHECK(jg["triangles"].get<uint64_t>() < jc["triangles"].get<uint64_t>());
}

TEST_CASE("sonovox mesh refuses bad arguments with a non-zero exit and writes nothing") {
  test::ScratchDir dir("cli-mesh-bad");
  CHECK(run("mesh phantom:8 --method nope --skin --out " + dir.file("a.glb")).code == 2);
  CHECK(run("mesh phantom:8 --method mc --skin --out " + dir.file("a.obj")).code == 2);
  CHECK(run("mesh phantom:8 --method mc --label 999 --out " + dir.file("a.glb")).code == 2);
  CHECK(run("mesh phantom:8 --method mc --skin --all --out " + dir.file("a.glb")).code == 2);
  CHECK(run("mesh /no/such/body --method mc --skin --out " + dir.file("a.glb")).code != 0);
  CHECK(dir.entries().empty());
}
