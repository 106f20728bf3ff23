// Regression tests for what the fuzz targets (tests/fuzz) found; docs/RELIABILITY.md lists the findings.
#include <cstring>

#include "robust_util.h"
#include "sonovox/volume/phantom.h"
#include "sonovox/volume/png_stack.h"
#include "sonovox/volume/vdb_io.h"

using namespace sonovox;
using namespace sonovox::robust;

namespace {

// Offset of the u32 length that precedes the first occurrence of `text` in `b`.
size_t length_before(const std::vector<uint8_t>& b, const std::string& text) {
  auto it = std::search(b.begin(), b.end(), text.begin(), text.end());
  REQUIRE(it != b.end());
  const size_t at = size_t(it - b.begin());
  REQUIRE(at >= 4);
  uint32_t len = 0;
  std::memcpy(&len, &b[at - 4], 4);
  REQUIRE(len == text.size());  // it is a length-prefixed string
  return at - 4;
}

}  // namespace

// fuzz_vdb, finding 1: in a 21 KB .vdb the type of the grid's file_bbox_max metadata was mutated from vec3i to
// vec4i. OpenVDB reads a registered type's own size (16 bytes), not the 12 written, the stream slips by 4
// bytes and the next "length" read (~1.7e9) made MetaMap::readMeta allocate 2 x 1.7 GB. read_vdb now walks
// the layout first: every length must fit in the file and fixed-size types must have their size.
TEST_CASE("fuzz regression: a .vdb metadata entry whose type size disagrees with its bytes is refused",
          "[robust][fuzz][vdb][memory]") {
  test::ScratchDir dir("robust_fuzz_vdb_type");
  auto ph = make_phantom({64.0, 0});
  REQUIRE(ph.ok());
  REQUIRE(write_vdb(*ph, dir.file("ok.vdb")).ok());
  auto b = file_bytes(dir.file("ok.vdb"));
  const size_t key = length_before(b, "file_bbox_max");
  const size_t type = key + 4 + 13;
  REQUIRE(std::string(b.begin() + long(type) + 4, b.begin() + long(type) + 9) == "vec3i");
  b[type + 7] = '4';  // vec3i -> vec4i
  put_bytes(dir.file("vec4i.vdb"), b);
  require_error(read_vdb(dir.file("vec4i.vdb")), ErrorCode::InvalidArgument,
                {"vec4i.vdb", "grid metadata", "type 'vec4i'", "has 12 bytes, expected 16"});
}

// The same class of input built directly: a metadata length of 1.7e9 in a small file.
TEST_CASE("fuzz regression: a .vdb metadata length of 1.7e9 is refused before OpenVDB allocates it",
          "[robust][fuzz][vdb][memory]") {
  test::ScratchDir dir("robust_fuzz_vdb_meta");
  auto ph = make_phantom({64.0, 0});
  REQUIRE(ph.ok());
  REQUIRE(write_vdb(*ph, dir.file("ok.vdb")).ok());
  auto b = file_bytes(dir.file("ok.vdb"));
  for (const std::string key : {"sonovox_source", "sonovox_tissues_tsv"}) {
    auto forged = b;
    const uint32_t huge = 1701603687;
    std::memcpy(&forged[length_before(forged, key)], &huge, 4);
    put_bytes(dir.file("forged.vdb"), forged);
    require_error(read_vdb(dir.file("forged.vdb")), ErrorCode::InvalidArgument,
                  {"forged.vdb", "grid metadata", "claims 1701603687 bytes"});
  }
  // The untouched file still reads.
  CHECK(read_vdb(dir.file("ok.vdb")).ok());
}

TEST_CASE("fuzz regression: .vdb grid offsets past the end of the file are refused", "[robust][fuzz][vdb]") {
  test::ScratchDir dir("robust_fuzz_vdb_offsets");
  auto ph = make_phantom({64.0, 0});
  REQUIRE(ph.ok());
  REQUIRE(write_vdb(*ph, dir.file("ok.vdb")).ok());
  auto b = file_bytes(dir.file("ok.vdb"));
  // The grid descriptor: "labels", its type, the (empty) instance parent, then three i64 offsets.
  const size_t name = length_before(b, "labels");
  const size_t type_len_at = name + 4 + 6;
  uint32_t type_len = 0;
  std::memcpy(&type_len, &b[type_len_at], 4);
  const size_t offsets = type_len_at + 4 + type_len + 4;  // + empty instance-parent string
  const int64_t far = int64_t(b.size()) * 1000;
  std::memcpy(&b[offsets + 16], &far, 8);  // end position
  put_bytes(dir.file("far.vdb"), b);
  require_error(read_vdb(dir.file("far.vdb")), ErrorCode::InvalidArgument, {"far.vdb", "grid offsets"});
}

// Found while writing fuzz_png_slice (a forged IHDR): decode resized its pixel vector to the header's
// width x height before reading any data — 1e6 x 1e6 threw std::bad_alloc out of the loader.
TEST_CASE("fuzz regression: a forged PNG header is refused before the pixel buffer is allocated", "[robust][fuzz][png]") {
  test::ScratchDir dir("robust_fuzz_png_header");
  std::vector<uint8_t> px(64, 136);
  REQUIRE(write_png_gray(dir.file("s.png"), 8, 8, px.data()));
  auto b = file_bytes(dir.file("s.png"));
  forge_png_size(b, 60000, 30000);  // 1.8 GB from ~100 bytes
  require_error(decode_png_slice(b.data(), b.size(), "forged.png"), ErrorCode::InvalidArgument,
                {"forged.png", "60000 x 30000", "more than its"});
}

// fuzz_vdb, finding 3: a forged compressed-block size inside an internal node's data made OpenVDB's
// io::bloscFromStream call new char[~7e18] (std::bad_alloc in a normal build, an abort under ASan). The
// layout walk (engine/volume/vdb_layout.cpp) now checks every block of the label grid's topology and leaf
// data against the bytes left in the grid before OpenVDB reads the file. data/fuzz_vdb_blosc_size.vdb is the
// fuzzer's input (a mutated phantom:64 .vdb, 21 KB).
TEST_CASE("fuzz regression: a .vdb with a forged blosc block size is refused before OpenVDB reads it", "[robust][fuzz][vdb]") {
  const std::string path = SONOVOX_ROBUST_DATA "/fuzz_vdb_blosc_size.vdb";
  require_error(read_vdb(path), ErrorCode::InvalidArgument,
                {"fuzz_vdb_blosc_size.vdb", "not a readable .vdb", "internal node values at byte 18997",
                 "claims 7017488215833260084 bytes"});
  test::ScratchDir out("robust_fuzz_vdb_blosc_out");
  require_cli_error(sonovox_cli("convert " + path + " " + out.file("b.vdb")), kInvalid, {"claims"}, out);
}

// fuzz_vdb, finding 7: an internal node's blosc payload that does not decompress (16 bytes for 264 values)
// made OpenVDB throw inside RootNode::readTopology after allocating the root child, which it then leaks
// (~270 KB a file); fuzz_vdb ran out of memory after 155,000 such inputs. The layout walk decompresses
// internal-node payloads first. data/fuzz_vdb_internal_payload.vdb is that input (a mutated phantom:64 .vdb).
TEST_CASE("fuzz regression: a .vdb internal node payload that does not decompress is refused before OpenVDB reads it",
          "[robust][fuzz][vdb]") {
  const std::string path = SONOVOX_ROBUST_DATA "/fuzz_vdb_internal_payload.vdb";
  require_error(read_vdb(path), ErrorCode::InvalidArgument,
                {"fuzz_vdb_internal_payload.vdb", "internal node values at byte 19005",
                 "16 blosc-compressed bytes do not decompress to the 264 expected"});
}

// fuzz_vdb, finding 8: a mutated UUID (a tab among its 36 characters) made OpenVDB's text parse of it
// (boost's operator>>) consume a different number of bytes, which shifted the grid descriptors: the next
// "string length" read was 3.4e9 and GridDescriptor::read allocated it. The walk now requires the canonical
// 36 characters. data/fuzz_vdb_uuid.vdb is the fuzzer's input (a mutated phantom:64 .vdb, 21 KB).
TEST_CASE("fuzz regression: a .vdb whose UUID is not 36 canonical characters is refused", "[robust][fuzz][vdb]") {
  const std::string path = SONOVOX_ROBUST_DATA "/fuzz_vdb_uuid.vdb";
  require_error(read_vdb(path), ErrorCode::InvalidArgument,
                {"fuzz_vdb_uuid.vdb", "the UUID at byte 25 is not 36 canonical characters (byte 58)"});
}
