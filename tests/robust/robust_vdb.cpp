// Bad-input catalogue, .vdb bodies: empty, wrong grid type, foreign metadata, truncated — each refused with
// the exact kind of error naming the file, the CLI exiting with the matching code and writing nothing.
// (The only OpenVDB-including source of the catalogue: it writes the foreign grids.)
#include <algorithm>
#include <cstring>

#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include "robust_util.h"
#include "sonovox/volume/phantom.h"
#include "sonovox/volume/vdb_io.h"
#include "volume/label_grid.h"

using namespace sonovox;
using namespace sonovox::robust;

namespace {

// A "labels" grid with label 180 at each voxel given.
LabelGrid::Ptr labels_grid(std::initializer_list<openvdb::Coord> voxels) {
  auto grid = LabelGrid::create(uint8_t(0));
  grid->setName("labels");
  for (const openvdb::Coord& c : voxels) grid->tree().setValue(c, uint8_t(180));
  return grid;
}

void require_info_fails(const std::string& body, int code, std::initializer_list<std::string> fragments) {
  test::ScratchDir out("robust_vdb_out");
  require_cli_error(sonovox_cli("convert " + body + " " + out.file("copy.vdb")), code, fragments, out);
}

}  // namespace

TEST_CASE("0-byte .vdb: InvalidArgument 'empty file (0 bytes)' naming it; convert exits 2, writes nothing",
          "[robust][vdb]") {
  test::ScratchDir dir("robust_vdb_empty");
  { std::ofstream(dir.file("zero.vdb")); }
  require_error(read_vdb(dir.file("zero.vdb")), ErrorCode::InvalidArgument, {"zero.vdb", "0 bytes"});
  require_info_fails(dir.file("zero.vdb"), kInvalid, {"zero.vdb", "0 bytes"});
}

TEST_CASE(".vdb of the wrong grid type: a float 'labels' grid is refused with both types named", "[robust][vdb]") {
  test::ScratchDir dir("robust_vdb_float");
  volume_internal::ensure_openvdb();
  auto grid = openvdb::FloatGrid::create(0.0f);
  grid->setName("labels");  // our grid name, the wrong value type
  grid->tree().setValue(openvdb::Coord(0, 0, 0), 180.0f);
  openvdb::io::File f(dir.file("float_labels.vdb"));
  f.write({grid});
  f.close();
  require_error(read_vdb(dir.file("float_labels.vdb")), ErrorCode::InvalidArgument,
                {"float_labels.vdb", "grid 'labels'", "Tree_float", "expected a uint8 label grid"});
  require_info_fails(dir.file("float_labels.vdb"), kInvalid, {"expected a uint8 label grid"});
}

TEST_CASE(".vdb of the wrong grid type: an int32 grid is refused too", "[robust][vdb]") {
  test::ScratchDir dir("robust_vdb_int");
  volume_internal::ensure_openvdb();
  auto grid = openvdb::Int32Grid::create(0);
  grid->setName("labels");
  grid->tree().setValue(openvdb::Coord(1, 1, 1), 180);
  openvdb::io::File f(dir.file("int_labels.vdb"));
  f.write({grid});
  f.close();
  require_error(read_vdb(dir.file("int_labels.vdb")), ErrorCode::InvalidArgument, {"int_labels.vdb", "int32"});
}

TEST_CASE(".vdb with a non-uniform transform is Unsupported (exit 5)", "[robust][vdb]") {
  test::ScratchDir dir("robust_vdb_transform");
  volume_internal::ensure_openvdb();
  auto grid = labels_grid({openvdb::Coord(0, 0, 0)});
  grid->setTransform(openvdb::math::Transform::createLinearTransform(openvdb::math::Mat4d(
      openvdb::math::Mat4d(1, 0, 0, 0, 0, 2, 0, 0, 0, 0, 3, 0, 0, 0, 0, 1))));
  openvdb::io::File f(dir.file("stretched.vdb"));
  f.write({grid});
  f.close();
  require_error(read_vdb(dir.file("stretched.vdb")), ErrorCode::Unsupported, {"stretched.vdb", "uniform voxels"});
  require_info_fails(dir.file("stretched.vdb"), kUnsupported, {"uniform voxels"});
}

TEST_CASE("truncated .vdb: the first half of a valid file is refused as unreadable", "[robust][vdb]") {
  test::ScratchDir dir("robust_vdb_truncated");
  auto ph = make_phantom({32.0, 0});
  REQUIRE(ph.ok());
  REQUIRE(write_vdb(*ph, dir.file("whole.vdb")).ok());
  auto b = file_bytes(dir.file("whole.vdb"));
  b.resize(b.size() / 2);
  put_bytes(dir.file("half.vdb"), b);
  require_error(read_vdb(dir.file("half.vdb")), ErrorCode::InvalidArgument, {"half.vdb", "not a readable .vdb"});
  require_info_fails(dir.file("half.vdb"), kInvalid, {"half.vdb"});
}

TEST_CASE(".vdb with a broken tissue table in its metadata is refused naming the metadata", "[robust][vdb]") {
  test::ScratchDir dir("robust_vdb_meta");
  volume_internal::ensure_openvdb();
  auto grid = labels_grid({openvdb::Coord(0, 0, 0)});
  grid->insertMeta("sonovox_tissues_tsv", openvdb::StringMetadata("this is\tnot a tissue table\n"));
  openvdb::io::File f(dir.file("badmeta.vdb"));
  f.write({grid});
  f.close();
  auto r = read_vdb(dir.file("badmeta.vdb"));
  require_error(r, ErrorCode::InvalidArgument, {"badmeta.vdb", "tissue table metadata"});
}

// The layout walk (engine/volume/vdb_layout.cpp) refuses sizes OpenVDB would allocate unchecked. A
// DelayedLoadMetadata entry (any name: OpenVDB reads it by its type) whose leaf count is forged to 2^30 would
// make io::DelayedLoadMetadata::readValue resize its mask to 1 GiB and its sizes to 8 GiB.
TEST_CASE("fuzz regression: a .vdb delayed-load metadata entry claiming 2^30 leaves is refused", "[robust][fuzz][vdb]") {
  test::ScratchDir dir("robust_vdb_delayed");
  volume_internal::ensure_openvdb();
  auto grid = labels_grid({openvdb::Coord(0, 0, 0)});
  openvdb::io::DelayedLoadMetadata dl;
  dl.resizeMask(4);
  dl.resizeCompressedSize(4);
  grid->insertMeta("sonovox_test_delayed", dl);
  openvdb::io::File f(dir.file("delayed.vdb"));
  f.write({grid});
  f.close();
  REQUIRE(read_vdb(dir.file("delayed.vdb")).ok());  // the valid entry reads
  auto b = file_bytes(dir.file("delayed.vdb"));
  const std::string type = "__delayedload";
  auto it = std::search(b.begin(), b.end(), type.begin(), type.end());
  REQUIRE(it != b.end());
  const size_t count_at = size_t(it - b.begin()) + type.size() + 4;  // after the value's u32 size
  const uint32_t leaves = 1u << 30;
  std::memcpy(&b[count_at], &leaves, 4);
  put_bytes(dir.file("forged.vdb"), b);
  require_error(read_vdb(dir.file("forged.vdb")), ErrorCode::InvalidArgument,
                {"forged.vdb", "delayed-load metadata", "claims 68719476736 bytes"});
}

// A root child repeated (or out of order) would replace an earlier one in the root's table and leak it.
TEST_CASE("fuzz regression: a .vdb whose root children repeat an origin is refused", "[robust][fuzz][vdb]") {
  test::ScratchDir dir("robust_vdb_root");
  volume_internal::ensure_openvdb();
  auto grid = labels_grid({openvdb::Coord(3, 3, 3), openvdb::Coord(4100, 3, 3)});  // root children at 0 and 4096
  openvdb::io::File f(dir.file("two.vdb"));
  f.setCompression(openvdb::io::COMPRESS_NONE);  // no compressed bytes that could hold the pattern below
  f.write({grid});
  f.close();
  REQUIRE(read_vdb(dir.file("two.vdb")).ok());
  auto b = file_bytes(dir.file("two.vdb"));
  const int32_t second[3] = {4096, 0, 0};
  const auto* p = reinterpret_cast<const uint8_t*>(second);
  auto it = std::search(b.begin(), b.end(), p, p + 12);
  REQUIRE(it != b.end());
  std::memset(&*it, 0, 4);  // now (0,0,0), the first child's origin
  put_bytes(dir.file("repeated.vdb"), b);
  require_error(read_vdb(dir.file("repeated.vdb")), ErrorCode::InvalidArgument,
                {"repeated.vdb", "root child origin", "out of order or repeated"});
}
