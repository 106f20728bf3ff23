// Fuzz target: the PNG-stack loader over a tiny folder. The input is split at "SVXSLICE" into up to three
// files written to a tmpfs folder; the first byte of each part picks its file name (number, stride, or an
// odd name), so listing, numbering, size checks, decoding and label validation all see fuzzed input.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "fuzz_util.h"
#include "sonovox/volume/png_stack.h"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sonovox;
  const fs::path dir = fuzz::scratch_dir() / "stack";
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  auto parts = fuzz::split(data, size, "SVXSLICE");
  int written = 0;
  for (size_t i = 0; i < parts.size() && written < 3; ++i) {
    std::string_view p = parts[i];
    if (p.empty()) continue;
    const uint8_t sel = uint8_t(p[0]);
    p.remove_prefix(1);
    std::string name;
    switch (sel % 8) {
      case 0: case 1: case 2: case 3: name = std::to_string(written * (1 + sel % 4)); break;  // stride 1..4
      case 4: name = std::to_string(-int(written) * 3 - 3); break;                          // negative numbers
      case 5: name = std::to_string(written * 8 + sel / 8); break;                          // maybe a gap
      case 6: name = "x" + std::to_string(written); break;                                  // not a number
      default: name = std::to_string(written) + ".5"; break;                                // not an integer
    }
    fuzz::write_file(dir / (name + ".png"), reinterpret_cast<const uint8_t*>(p.data()), p.size());
    ++written;
  }
  PngStackDesc desc;
  desc.folder = dir.string();
  if (size > 0 && data[0] & 1) desc.voxel_mm = 1.0 + (data[0] >> 4);
  auto v = load_png_stack(desc);
  if (v.ok()) {
    (void)v->active_bbox();
    (void)v->active_voxels();
  }
  fs::remove_all(dir, ec);
  return 0;
}
