// Bad-input catalogue, PNG label stacks: every malformed slice or folder is refused with the exact kind of
// error and a message that names the file (and the pixel, number or size), the CLI exits with the matching
// code, and nothing is written — no output, no temporary.
#include <atomic>

#include "robust_util.h"
#include "sonovox/volume/label_volume.h"
#include "sonovox/volume/png_stack.h"

using namespace sonovox;
using namespace sonovox::robust;

namespace {

void slice_file(const test::ScratchDir& dir, const std::string& name, int w = 12, int h = 10, int k = 0) {
  auto px = label_slice(w, h, k);
  REQUIRE(write_png_gray(dir.file(name), w, h, px.data()));
}

// `sonovox convert FOLDER OUT/body.vdb` must fail with `code`, naming `fragments`, and write nothing.
void require_convert_fails(const test::ScratchDir& in, int code, std::initializer_list<std::string> fragments) {
  test::ScratchDir out(std::string("robust_png_out_") + std::to_string(code));
  auto r = sonovox_cli("convert " + in.str() + " " + out.file("body.vdb"));
  require_cli_error(r, code, fragments, out);
}

}  // namespace

TEST_CASE("truncated PNG: a slice cut at 60 % is InvalidArgument naming it; convert exits 2, writes nothing",
          "[robust][png]") {
  test::ScratchDir dir("robust_png_truncated");
  slice_file(dir, "0000.png", 40, 30, 0);
  slice_file(dir, "0001.png", 40, 30, 1);
  auto b = file_bytes(dir.file("0001.png"));
  b.resize(b.size() * 6 / 10);
  put_bytes(dir.file("0001.png"), b);
  require_error(load_png_stack({dir.str()}), ErrorCode::InvalidArgument, {"0001.png", "truncated"});
  require_convert_fails(dir, kInvalid, {"0001.png", "truncated"});
}

TEST_CASE("truncated PNG: a header claiming more pixels than the file can hold is refused before decoding",
          "[robust][png]") {
  test::ScratchDir dir("robust_png_truncated_header");
  slice_file(dir, "0000.png", 8, 8);
  auto b = file_bytes(dir.file("0000.png"));
  forge_png_size(b, 20000, 20000);  // 400 MB of pixels from a ~100-byte file
  put_bytes(dir.file("0000.png"), b);
  auto r = decode_png_slice(b.data(), b.size(), "forged.png");
  require_error(r, ErrorCode::InvalidArgument, {"forged.png", "truncated PNG", "20000 x 20000"});
  require_convert_fails(dir, kInvalid, {"0000.png", "20000 x 20000"});
}

TEST_CASE("corrupt PNG: a bad IHDR checksum is InvalidArgument 'corrupt PNG header' naming the file", "[robust][png]") {
  test::ScratchDir dir("robust_png_crc");
  slice_file(dir, "0000.png");
  auto b = file_bytes(dir.file("0000.png"));
  b[30] ^= 0xff;  // IHDR CRC
  put_bytes(dir.file("0000.png"), b);
  require_error(load_png_stack({dir.str()}), ErrorCode::InvalidArgument, {"0000.png", "corrupt PNG header"});
  require_convert_fails(dir, kInvalid, {"0000.png", "corrupt PNG header"});
}

TEST_CASE("corrupt PNG: a file that is not a PNG at all is refused by its signature", "[robust][png]") {
  test::ScratchDir dir("robust_png_signature");
  slice_file(dir, "0000.png");
  { std::ofstream(dir.file("0001.png")) << "GIF89a this is a GIF pretending to be a slice"; }
  require_error(load_png_stack({dir.str()}), ErrorCode::InvalidArgument, {"0001.png", "not a PNG file", "bad signature"});
}

TEST_CASE("corrupt PNG: a broken zlib stream in IDAT is 'corrupt PNG data'", "[robust][png]") {
  test::ScratchDir dir("robust_png_zlib");
  slice_file(dir, "0000.png", 32, 32);
  auto b = file_bytes(dir.file("0000.png"));
  // IDAT follows IHDR (8 + 25 bytes); its data starts 8 bytes after the chunk start. Break the zlib header.
  REQUIRE(std::string(b.begin() + 37, b.begin() + 41) == "IDAT");
  b[41] = 0x00;
  b[42] = 0x00;
  put_bytes(dir.file("0000.png"), b);
  require_error(load_png_stack({dir.str()}), ErrorCode::InvalidArgument, {"0000.png", "corrupt PNG"});
}

TEST_CASE("16-bit PNG: refused with the depth found, the CLI exits 2", "[robust][png]") {
  test::ScratchDir dir("robust_png_16");
  std::vector<uint8_t> px(10 * 10 * 2, 0);
  for (size_t i = 0; i < px.size(); i += 2) px[i] = 136;
  write_png_any(dir.file("0000.png"), 10, 10, 16, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, px, 1);
  require_error(load_png_stack({dir.str()}), ErrorCode::InvalidArgument,
                {"0000.png", "expected an 8-bit grayscale PNG", "16-bit grayscale"});
  require_convert_fails(dir, kInvalid, {"16-bit grayscale"});
}

TEST_CASE("RGB PNG: a colour slice among gray ones is refused, naming the file and 'RGB'", "[robust][png]") {
  test::ScratchDir dir("robust_png_rgb_mid");
  slice_file(dir, "0000.png");
  std::vector<uint8_t> rgb(12 * 10 * 3, 180);
  REQUIRE(write_png_rgb(dir.file("0001.png"), 12, 10, rgb.data()));
  slice_file(dir, "0002.png");
  require_error(load_png_stack({dir.str()}), ErrorCode::InvalidArgument, {"0001.png", "8-bit RGB"});
  require_convert_fails(dir, kInvalid, {"0001.png", "RGB"});
}

TEST_CASE("palette PNG: an indexed-colour slice is refused with the format found", "[robust][png]") {
  test::ScratchDir dir("robust_png_palette");
  std::vector<uint8_t> px(12 * 10, 136);
  write_png_any(dir.file("0000.png"), 12, 10, 8, PNG_COLOR_TYPE_PALETTE, PNG_INTERLACE_NONE, px, 1);
  require_error(load_png_stack({dir.str()}), ErrorCode::InvalidArgument, {"0000.png", "palette"});
}

TEST_CASE("interlaced PNG: Unsupported naming the file, the CLI exits 5", "[robust][png]") {
  test::ScratchDir dir("robust_png_interlaced");
  auto px = label_slice(12, 10, 0);
  write_png_any(dir.file("0000.png"), 12, 10, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_ADAM7, px, 1);
  require_error(load_png_stack({dir.str()}), ErrorCode::Unsupported, {"0000.png", "interlaced"});
  require_convert_fails(dir, kUnsupported, {"interlaced"});
}

TEST_CASE("mixed slice sizes: a taller slice is refused naming it and both sizes; convert exits 2", "[robust][png]") {
  test::ScratchDir dir("robust_png_mixed");
  slice_file(dir, "-002.png", 12, 10);
  slice_file(dir, "0000.png", 12, 11);
  require_error(load_png_stack({dir.str()}), ErrorCode::InvalidArgument, {"0000.png", "12 x 11", "expected 12 x 10"});
  require_convert_fails(dir, kInvalid, {"0000.png", "12 x 11"});
}

TEST_CASE("gap in numbering: a missing slice in a 2 mm stack is named; convert exits 2", "[robust][png]") {
  test::ScratchDir dir("robust_png_gap");
  for (const char* n : {"0010.png", "0012.png", "0014.png", "0018.png"}) slice_file(dir, n);
  require_error(load_png_stack({dir.str()}), ErrorCode::InvalidArgument, {"gap", "expected slice 16", "0018.png"});
  require_convert_fails(dir, kInvalid, {"gap"});
}

TEST_CASE("gap in numbering: a duplicate number (0003 and 003) is refused", "[robust][png]") {
  test::ScratchDir dir("robust_png_duplicate");
  slice_file(dir, "0002.png");
  slice_file(dir, "0003.png");
  slice_file(dir, "003.png");
  require_error(load_png_stack({dir.str()}), ErrorCode::InvalidArgument, {"duplicate slice number 3"});
}

TEST_CASE("unknown label: a gray value outside the tissue table is refused naming file, pixel and value",
          "[robust][png]") {
  test::ScratchDir dir("robust_png_label");
  slice_file(dir, "0000.png");
  auto px = label_slice(12, 10, 1);
  px[size_t(9) * 12 + 11] = 255;  // last pixel; 255 is not an AustinMan label
  REQUIRE(write_png_gray(dir.file("0001.png"), 12, 10, px.data()));
  require_error(load_png_stack({dir.str()}), ErrorCode::InvalidArgument,
                {"0001.png", "x=11, y=9", "value 255", "not a label"});
  require_convert_fails(dir, kInvalid, {"value 255"});
}

TEST_CASE("empty folder: InvalidArgument 'no .png slices'; a folder of only other files too", "[robust][png]") {
  test::ScratchDir dir("robust_png_empty");
  require_error(load_png_stack({dir.str()}), ErrorCode::InvalidArgument, {dir.str(), "no .png slices"});
  require_convert_fails(dir, kInvalid, {"no .png slices"});
  { std::ofstream(dir.file("README.txt")) << "not a slice"; }
  require_error(load_png_stack({dir.str()}), ErrorCode::InvalidArgument, {"no .png slices"});
}

TEST_CASE("missing folder: NotFound naming it, the CLI exits 3", "[robust][png]") {
  test::ScratchDir dir("robust_png_missing");
  require_error(load_png_stack({dir.file("no_such_stack")}), ErrorCode::NotFound, {"no_such_stack", "no such"});
  test::ScratchDir out("robust_png_missing_out");
  require_cli_error(sonovox_cli("convert " + dir.file("no_such_stack") + " " + out.file("b.vdb")), kNotFound,
                    {"no_such_stack"}, out);
}

TEST_CASE("volume larger than memory: a forged 1e6 x 1e6 slice header is OutOfMemory before allocating; exit 6",
          "[robust][png][memory]") {
  test::ScratchDir dir("robust_png_huge");
  slice_file(dir, "0000.png", 8, 8);
  auto b = file_bytes(dir.file("0000.png"));
  forge_png_size(b, 1000000, 1000000);  // 1 TB of pixels (libpng's own limit is 1e6 per side)
  put_bytes(dir.file("0000.png"), b);
  // Under ASan a 1 TB allocation attempt would itself abort the test: returning proves none was made.
  require_error(decode_png_slice(b.data(), b.size(), "huge.png"), ErrorCode::OutOfMemory,
                {"huge.png", "1000000 x 1000000", "memory available"});
  require_convert_fails(dir, kOutOfMemory, {"0000.png", "memory available"});
}

TEST_CASE("volume larger than memory: from_slices refuses a 2e6 x 2e6 stack before filling any slice",
          "[robust][memory]") {
  std::atomic<int> calls{0};
  SliceStackGeometry g{2000000, 2000000, 64, 1.0, {0, 0, 0}};
  auto v = LabelVolume::from_slices(g, [&](int, uint8_t*) {
    ++calls;
    return ok_status();
  });
  require_error(v, ErrorCode::OutOfMemory, {"2000000 x 2000000 x 64", "working memory", "memory available"});
  CHECK(calls.load() == 0);
}
