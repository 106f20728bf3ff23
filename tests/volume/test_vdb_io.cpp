// .vdb round trip and refusal of files that are not ours.
#include <fstream>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <openvdb/io/File.h>

#include "sonovox/volume/phantom.h"
#include "sonovox/volume/vdb_io.h"
#include "test_support.h"
#include "volume/label_grid.h"

using namespace sonovox;
using Catch::Matchers::ContainsSubstring;

namespace {
Result<LabelVolume> small_volume() {
  SliceStackGeometry g{30, 20, 25, 2.0, {-7, 3, 11}};
  auto v = LabelVolume::from_slices(g, [](int k, uint8_t* out) {
    for (int i = 0; i < 600; ++i) out[i] = ((i + k) % 5 == 0) ? 0 : ((i * 7 + k) % 3 == 0 ? 84 : 180);
    return ok_status();
  });
  if (v) v->set_metadata({"unit test", "test_vdb_io small_volume"});
  if (v) v->set_tissues(TissueTable::builtin());
  return v;
}
}  // namespace

TEST_CASE(".vdb round trip keeps every label, the transform and the metadata") {
  test::ScratchDir dir("vdb_roundtrip");
  auto v = small_volume();
  REQUIRE(v.ok());
  const std::string path = dir.file("body.vdb");
  REQUIRE(write_vdb(*v, path).ok());
  auto r = read_vdb(path);
  REQUIRE(r.ok());
  CHECK(r->voxel_mm() == 2.0);
  CHECK(r->origin_mm() == glm::dvec3(-7, 3, 11));
  CHECK(r->active_voxels() == v->active_voxels());
  CHECK(r->label_histogram() == v->label_histogram());
  CHECK(r->metadata().source == "unit test");
  CHECK(r->metadata().provenance == "test_vdb_io small_volume");
  CHECK(r->tissues().size() == TissueTable::builtin().size());
  for (int z = -1; z <= 25; ++z)
    for (int y = -1; y <= 20; ++y)
      for (int x = -1; x <= 30; ++x) REQUIRE(r->label_at({x, y, z}) == v->label_at({x, y, z}));
  CHECK(dir.entries() == std::vector<std::string>{"body.vdb"});  // no temporary left behind
}

TEST_CASE("a 0-byte .vdb, a missing one and a garbage one are refused") {
  test::ScratchDir dir("vdb_bad");
  { std::ofstream(dir.file("empty.vdb")); }
  auto e = read_vdb(dir.file("empty.vdb"));
  REQUIRE_FALSE(e.ok());
  CHECK_THAT(e.error().message, ContainsSubstring("empty.vdb") && ContainsSubstring("0 bytes"));

  auto m = read_vdb(dir.file("missing.vdb"));
  REQUIRE_FALSE(m.ok());
  CHECK(m.error().code == ErrorCode::NotFound);

  { std::ofstream(dir.file("junk.vdb")) << "this is not an OpenVDB file at all, just some text\n"; }
  auto j = read_vdb(dir.file("junk.vdb"));
  REQUIRE_FALSE(j.ok());
  CHECK_THAT(j.error().message, ContainsSubstring("junk.vdb") && ContainsSubstring("not a readable .vdb"));
}

TEST_CASE("a .vdb holding a float grid is refused with the type found") {
  test::ScratchDir dir("vdb_float");
  volume_internal::ensure_openvdb();
  auto grid = openvdb::FloatGrid::create(0.0f);
  grid->setName("density");
  grid->tree().setValue(openvdb::Coord(1, 2, 3), 1.5f);
  openvdb::io::File f(dir.file("float.vdb"));
  f.write({grid});
  f.close();
  auto r = read_vdb(dir.file("float.vdb"));
  REQUIRE_FALSE(r.ok());
  CHECK_THAT(r.error().message, ContainsSubstring("Tree_float") && ContainsSubstring("expected a uint8 label grid"));
}

TEST_CASE("writing into a missing folder fails cleanly") {
  test::ScratchDir dir("vdb_write_fail");
  auto v = small_volume();
  REQUIRE(v.ok());
  Status st = write_vdb(*v, dir.file("nope/body.vdb"));
  REQUIRE_FALSE(st.ok());
  CHECK(st.error().code == ErrorCode::Io);
  CHECK(dir.entries().empty());
}
