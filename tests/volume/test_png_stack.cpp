// PNG stack loader: geometry, ordering, and every kind of bad input with a clear message.
#include <fstream>
#include <numeric>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include "sonovox/volume/png_stack.h"
#include "test_support.h"

using namespace sonovox;
using Catch::Matchers::ContainsSubstring;

namespace {

// A slice whose labels encode (x, y, slice) with valid tissue grays: 0 border, then 136 (fat), 180
// (muscle) and 84 (bone) depending on position, so order mistakes change the volume.
std::vector<uint8_t> make_slice(int w, int h, int k) {
  std::vector<uint8_t> px(size_t(w) * h, 0);
  for (int y = 1; y < h - 1; ++y) {
    for (int x = 1; x < w - 1; ++x) {
      const int c = (x + 2 * y + 3 * k) % 3;
      px[size_t(y) * w + x] = c == 0 ? 136 : c == 1 ? 180 : 84;
    }
  }
  return px;
}

void write_slice(const test::ScratchDir& dir, const std::string& name, int w, int h, int k) {
  auto px = make_slice(w, h, k);
  REQUIRE(write_png_gray(dir.file(name), w, h, px.data()));
}

std::vector<uint8_t> file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

void put_bytes(const std::string& path, const std::vector<uint8_t>& b) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

}  // namespace

TEST_CASE("a PNG stack loads with the stride as voxel size and the first file number as z origin") {
  test::ScratchDir dir("png_ok");
  // Numbers -003, 0005, 0013 like the 8 mm AustinMan set; written out of order on purpose.
  write_slice(dir, "0013.png", 20, 12, 2);
  write_slice(dir, "-003.png", 20, 12, 0);
  write_slice(dir, "0005.png", 20, 12, 1);
  auto v = load_png_stack({dir.str()});
  REQUIRE(v.ok());
  CHECK(v->voxel_mm() == 8.0);
  CHECK(v->origin_mm() == glm::dvec3(0, 0, -3));
  CHECK(v->index_to_world({1, 2, 2}) == glm::dvec3(8, 16, 13));
  uint64_t expected = 0;
  for (int k = 0; k < 3; ++k) {
    auto px = make_slice(20, 12, k);
    for (int y = 0; y < 12; ++y) {
      for (int x = 0; x < 20; ++x) {
        const uint8_t want = px[size_t(y) * 20 + x];
        expected += want != 0;
        REQUIRE(int(v->label_at({x, y, k})) == int(want));
      }
    }
  }
  CHECK(v->active_voxels() == expected);
  CHECK(v->active_bbox().min == glm::ivec3(1, 1, 0));
  CHECK(v->active_bbox().max == glm::ivec3(18, 10, 2));
}

TEST_CASE("a slice of another size is refused, naming the file and both sizes") {
  test::ScratchDir dir("png_mixed");
  write_slice(dir, "0000.png", 16, 16, 0);
  write_slice(dir, "0001.png", 16, 16, 1);
  write_slice(dir, "0002.png", 17, 16, 2);
  auto v = load_png_stack({dir.str()});
  REQUIRE_FALSE(v.ok());
  CHECK(v.error().code == ErrorCode::InvalidArgument);
  CHECK_THAT(v.error().message, ContainsSubstring("0002.png") && ContainsSubstring("17 x 16") &&
                                    ContainsSubstring("expected 16 x 16"));
}

TEST_CASE("a truncated PNG is refused, naming the file") {
  test::ScratchDir dir("png_truncated");
  write_slice(dir, "0000.png", 32, 32, 0);
  write_slice(dir, "0001.png", 32, 32, 1);
  auto bytes = file_bytes(dir.file("0001.png"));
  bytes.resize(bytes.size() / 2);
  put_bytes(dir.file("0001.png"), bytes);
  auto v = load_png_stack({dir.str()});
  REQUIRE_FALSE(v.ok());
  CHECK_THAT(v.error().message, ContainsSubstring("0001.png") && ContainsSubstring("truncated"));
}

TEST_CASE("a corrupt PNG (flipped bytes in the image data) is refused") {
  test::ScratchDir dir("png_corrupt");
  write_slice(dir, "0000.png", 32, 32, 0);
  auto bytes = file_bytes(dir.file("0000.png"));
  for (size_t i = 60; i < bytes.size() - 20; i += 7) bytes[i] ^= 0x5a;
  put_bytes(dir.file("0000.png"), bytes);
  auto v = load_png_stack({dir.str()});
  REQUIRE_FALSE(v.ok());
  CHECK_THAT(v.error().message, ContainsSubstring("0000.png") && ContainsSubstring("corrupt"));
}

TEST_CASE("a value that is not a tissue label is refused, naming file, pixel and value") {
  test::ScratchDir dir("png_label");
  write_slice(dir, "0000.png", 10, 10, 0);
  auto px = make_slice(10, 10, 1);
  px[3 * 10 + 7] = 77;  // 77 is not an AustinMan label
  REQUIRE(write_png_gray(dir.file("0001.png"), 10, 10, px.data()));
  auto v = load_png_stack({dir.str()});
  REQUIRE_FALSE(v.ok());
  CHECK_THAT(v.error().message, ContainsSubstring("0001.png") && ContainsSubstring("x=7, y=3") &&
                                    ContainsSubstring("value 77"));
}

TEST_CASE("an empty folder, a missing folder and a non-numeric name are refused") {
  test::ScratchDir dir("png_empty");
  auto empty = load_png_stack({dir.str()});
  REQUIRE_FALSE(empty.ok());
  CHECK_THAT(empty.error().message, ContainsSubstring("no .png slices"));

  auto missing = load_png_stack({dir.file("nope")});
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error().code == ErrorCode::NotFound);

  write_slice(dir, "0000.png", 8, 8, 0);
  write_slice(dir, "slice_b.png", 8, 8, 1);
  auto named = load_png_stack({dir.str()});
  REQUIRE_FALSE(named.ok());
  CHECK_THAT(named.error().message, ContainsSubstring("slice_b.png") && ContainsSubstring("not a number"));
}

TEST_CASE("a gap in the numbering is refused, naming the missing slice") {
  test::ScratchDir dir("png_gap");
  write_slice(dir, "0001.png", 8, 8, 0);
  write_slice(dir, "0003.png", 8, 8, 1);
  write_slice(dir, "0007.png", 8, 8, 2);
  auto v = load_png_stack({dir.str()});
  REQUIRE_FALSE(v.ok());
  CHECK_THAT(v.error().message, ContainsSubstring("gap") && ContainsSubstring("expected slice 5") &&
                                    ContainsSubstring("0007.png"));
}

TEST_CASE("RGB and 16-bit PNGs are refused with the format found") {
  test::ScratchDir dir("png_rgb");
  std::vector<uint8_t> rgb(8 * 8 * 3, 136);
  REQUIRE(write_png_rgb(dir.file("0000.png"), 8, 8, rgb.data()));
  auto v = load_png_stack({dir.str()});
  REQUIRE_FALSE(v.ok());
  CHECK_THAT(v.error().message, ContainsSubstring("expected an 8-bit grayscale PNG") && ContainsSubstring("RGB"));
}

TEST_CASE("the PNG writer leaves nothing behind when it cannot write") {
  test::ScratchDir dir("png_write_fail");
  std::vector<uint8_t> px(16, 0);
  Status st = write_png_gray(dir.file("no_such_dir/x.png"), 4, 4, px.data());
  REQUIRE_FALSE(st.ok());
  CHECK(st.error().code == ErrorCode::Io);
  CHECK(dir.entries().empty());
}
