// Export → re-import round trips (.glb through tinygltf, binary .ply) and refusals that leave nothing.
#include <filesystem>

#include <catch2/catch_test_macros.hpp>

#include "mesh_test_util.h"
#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/mesh/mesh_io.h"
#include "test_support.h"

using namespace sonovox;

namespace {

MeshSet sample_set() {
  const LabelVolume v = mesh_test::make_random({30, 28, 26}, 5, {180, 84, 136}, 2, 0.2);
  auto m = marching_cubes_cpu(v, {LayerSelection::all_labels()});
  REQUIRE(m.ok());
  REQUIRE(m->layers.size() == 3);
  return std::move(m).value();
}

void require_equal(const MeshSet& a, const MeshSet& b) {
  REQUIRE(a.layers.size() == b.layers.size());
  for (size_t i = 0; i < a.layers.size(); ++i) {
    CHECK(a.layers[i].label == b.layers[i].label);
    CHECK(a.layers[i].name == b.layers[i].name);
    CHECK(a.layers[i].color_rgb == b.layers[i].color_rgb);
    CHECK(a.layers[i].positions_mm == b.layers[i].positions_mm);
    CHECK(a.layers[i].normals == b.layers[i].normals);
    CHECK(a.layers[i].indices == b.layers[i].indices);
  }
}

}  // namespace

TEST_CASE("a .glb and a .ply round trip keep every layer: name, colour, label, vertices, normals, triangles") {
  const MeshSet m = sample_set();
  for (const char* name : {"body.glb", "body.PLY"}) {
    test::ScratchDir dir("mesh-io");
    INFO(name);
    REQUIRE(write_mesh(m, dir.file(name)).ok());
    const bool glb = std::string(name).ends_with(".glb");
    auto back = glb ? read_glb(dir.file(name)) : read_ply(dir.file(name));
    if (!back) FAIL(back.error().message);
    require_equal(m, *back);
    CHECK(dir.entries() == std::vector<std::string>{name});  // no temporary left
  }
}

TEST_CASE("export refuses an unknown extension or a missing folder and writes nothing") {
  test::ScratchDir dir("mesh-bad");
  const MeshSet m = sample_set();
  auto st = write_mesh(m, dir.file("body.obj"));
  REQUIRE_FALSE(st.ok());
  CHECK(st.error().message.find(".glb or .ply") != std::string::npos);
  CHECK_FALSE(write_mesh(m, dir.file("missing/body.glb")).ok());
  CHECK(dir.entries().empty());
  auto bad = read_ply(dir.file("nothing.ply"));
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().code == ErrorCode::NotFound);
}
