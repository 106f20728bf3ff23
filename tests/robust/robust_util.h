#pragma once
// Helpers of the bad-input catalogue: exact error checks, the CLI with its exit code and stderr, PNGs of
// any format (16-bit, palette, interlaced) and byte-level edits of valid files.
#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include "run_command.h"
#include "sonovox/result.h"
#include "test_support.h"

namespace sonovox::robust {

using Catch::Matchers::ContainsSubstring;

// A Result/Status must be an error of exactly `code` whose message contains every fragment.
template <class R>
void require_error(const R& r, ErrorCode code, std::initializer_list<std::string> fragments) {
  REQUIRE_FALSE(r.ok());
  INFO("message: " << r.error().message);
  CHECK(to_string(r.error().code) == std::string(to_string(code)));
  for (const std::string& f : fragments) CHECK_THAT(r.error().message, ContainsSubstring(f));
}

// The CLI exit codes (plugins/cli/cli_util.h report()).
enum Exit { kInvalid = 2, kNotFound = 3, kIo = 4, kUnsupported = 5, kOutOfMemory = 6, kDeviceLost = 7 };

// Runs `sonovox ARGS`, stderr folded into out.
inline test::CommandResult sonovox_cli(const std::string& args) {
  return test::run_command(test::cli() + " " + args + " 2>&1");
}

// Checks a CLI failure: exit code, a message fragment on stderr, and that `dir` holds exactly `keep`.
inline void require_cli_error(const test::CommandResult& r, int exit_code, std::initializer_list<std::string> fragments,
                              const test::ScratchDir& dir, std::vector<std::string> keep = {}) {
  INFO("output: " << r.out);
  CHECK(r.exit_code == exit_code);
  for (const std::string& f : fragments) CHECK_THAT(r.out, ContainsSubstring(f));
  auto entries = dir.entries();
  std::sort(entries.begin(), entries.end());
  std::sort(keep.begin(), keep.end());
  CHECK(entries == keep);  // no output, no temporary left behind
}

inline std::vector<uint8_t> file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

inline void put_bytes(const std::string& path, const std::vector<uint8_t>& b) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

// Writes a PNG of any libpng format: `rows` holds height rows of png_get_rowbytes bytes each.
inline void write_png_any(const std::string& path, int w, int h, int depth, int color_type, int interlace,
                          const std::vector<uint8_t>& data, int channels) {
  FILE* f = std::fopen(path.c_str(), "wb");
  REQUIRE(f != nullptr);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  REQUIRE(setjmp(png_jmpbuf(png)) == 0);
  png_init_io(png, f);
  png_set_IHDR(png, info, png_uint_32(w), png_uint_32(h), depth, color_type, interlace, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (color_type == PNG_COLOR_TYPE_PALETTE) {
    png_color pal[256];
    for (int i = 0; i < 256; ++i) pal[i] = {png_byte(i), png_byte(i), png_byte(i)};
    png_set_PLTE(png, info, pal, 256);
  }
  png_write_info(png, info);
  if (depth == 16) png_set_swap(png);  // rows hold little-endian uint16
  const size_t row_bytes = size_t(w) * channels * (depth / 8);
  std::vector<png_bytep> rows(h);
  for (int y = 0; y < h; ++y) rows[y] = const_cast<png_bytep>(data.data() + y * row_bytes);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
}

// Rewrites a PNG's IHDR width/height (big-endian at bytes 16..23) and fixes the chunk's CRC, so the header
// is valid but lies about the size.
inline void forge_png_size(std::vector<uint8_t>& b, uint32_t w, uint32_t h) {
  REQUIRE(b.size() > 33);
  for (int i = 0; i < 4; ++i) {
    b[16 + i] = uint8_t(w >> (24 - 8 * i));
    b[20 + i] = uint8_t(h >> (24 - 8 * i));
  }
  const uLong crc = crc32(0L, b.data() + 12, 17);  // "IHDR" + 13 data bytes
  for (int i = 0; i < 4; ++i) b[29 + i] = uint8_t(crc >> (24 - 8 * i));
}

// Valid tissue labels (fat, muscle, bone) in a pattern, 0 at the border.
inline std::vector<uint8_t> label_slice(int w, int h, int k) {
  std::vector<uint8_t> px(size_t(w) * h, 0);
  for (int y = 1; y < h - 1; ++y)
    for (int x = 1; x < w - 1; ++x) {
      const int c = (x + y + k) % 3;
      px[size_t(y) * w + x] = c == 0 ? 136 : c == 1 ? 180 : 84;
    }
  return px;
}

}  // namespace sonovox::robust
