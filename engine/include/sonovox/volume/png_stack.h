#pragma once
// Loader for AustinMan-style label stacks: a folder of 8-bit grayscale PNG slices named by the index of
// the 1 mm slice they stand for (0000.png, 0001.png, …, also negative: -003.png). Slices sort by the
// number's value; the numbering stride is the voxel size in mm (1, 2, 8). Frame: x along image columns,
// y along image rows, z along slices (+z feet to head), voxel (i, j) of an s-mm stack at x = i*s, y = j*s,
// z = file number (mm).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sonovox/result.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

struct PngStackDesc {
  std::string folder;
  // Labels must be in this table (default: the built-in tissue table).
  const TissueTable* tissues = nullptr;
  // Voxel size when the folder holds a single slice (no stride to read it from); else checked.
  std::optional<double> voxel_mm;
};

struct SliceFile {
  int number = 0;      // the 1 mm slice index in the name
  std::string path;
};

// Lists and validates the slice files: every entry *.png with an integer name, sorted by value, with one
// constant stride. Errors name the offending file or the missing number.
Result<std::vector<SliceFile>> list_png_stack(const std::string& folder);

// One decoded slice.
struct PngSlice {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> pixels;  // row-major
};

// Decodes an 8-bit, non-interlaced grayscale PNG (other formats are refused, with the format found).
// `name` is used in error messages. Exposed for tests and fuzzing.
Result<PngSlice> decode_png_slice(const uint8_t* data, size_t size, const std::string& name);
// Decodes into a caller's buffer of expected size; errors if the size differs.
Status decode_png_slice_into(const std::string& path, int expected_width, int expected_height, uint8_t* out);

Result<LabelVolume> load_png_stack(const PngStackDesc& desc, const ProgressFn& progress = {});

// Writes an 8-bit grayscale PNG (tests, slice images). Atomic: written to a temporary and renamed.
Status write_png_gray(const std::string& path, int width, int height, const uint8_t* pixels);
// Writes an 8-bit RGB PNG, atomically.
Status write_png_rgb(const std::string& path, int width, int height, const uint8_t* rgb);

}  // namespace sonovox
