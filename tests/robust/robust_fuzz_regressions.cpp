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

// fuzz_vdb, finding 1: a 21 KB .vdb whose grid-metadata name length was changed to ~1.7e9 made OpenVDB's
// MetaMap::readMeta allocate 2 x 1.7 GB before failing. read_vdb now walks the layout first.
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
