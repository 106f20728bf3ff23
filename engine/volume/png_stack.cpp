#include "sonovox/volume/png_stack.h"

#include <png.h>

#include <algorithm>
#include <charconv>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

#include "sonovox/atomic_file.h"
#include "sonovox/host_memory.h"

namespace fs = std::filesystem;

namespace sonovox {

namespace {

// libpng reports errors through longjmp; we collect the text and return it as an Error.
struct PngErrorState {
  std::string message;
};

void png_error_fn(png_structp png, png_const_charp msg) {
  auto* st = static_cast<PngErrorState*>(png_get_error_ptr(png));
  if (st) st->message = msg;
  png_longjmp(png, 1);
}
void png_warning_fn(png_structp, png_const_charp) {}

struct MemReader {
  const uint8_t* data;
  size_t size;
  size_t pos;
};

void png_read_mem(png_structp png, png_bytep out, png_size_t n) {
  auto* r = static_cast<MemReader*>(png_get_io_ptr(png));
  if (r->pos + n > r->size) png_error(png, "unexpected end of file (truncated PNG)");
  std::memcpy(out, r->data + r->pos, n);
  r->pos += n;
}

const char* color_type_name(int t) {
  switch (t) {
    case PNG_COLOR_TYPE_GRAY: return "grayscale";
    case PNG_COLOR_TYPE_GRAY_ALPHA: return "grayscale+alpha";
    case PNG_COLOR_TYPE_RGB: return "RGB";
    case PNG_COLOR_TYPE_RGB_ALPHA: return "RGBA";
    case PNG_COLOR_TYPE_PALETTE: return "palette";
  }
  return "unknown";
}

// libpng's longjmp must not cross C++ objects with destructors, so each stage that can fail is a small
// function whose frame holds none; all state lives in a DecodeJob owned by the caller.
struct DecodeJob {
  png_structp png = nullptr;
  png_infop info = nullptr;
  MemReader reader{};
  PngErrorState err;
  int w = 0, h = 0, depth = 0, ctype = 0, interlace = 0;
  std::vector<png_bytep> rows;
  ~DecodeJob() {
    if (png) png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
  }
};

bool stage_header(DecodeJob* j) {
  if (setjmp(png_jmpbuf(j->png))) return false;
  png_set_read_fn(j->png, &j->reader, png_read_mem);
  png_read_info(j->png, j->info);
  j->w = int(png_get_image_width(j->png, j->info));
  j->h = int(png_get_image_height(j->png, j->info));
  j->depth = png_get_bit_depth(j->png, j->info);
  j->ctype = png_get_color_type(j->png, j->info);
  j->interlace = png_get_interlace_type(j->png, j->info);
  return true;
}

bool stage_pixels(DecodeJob* j) {
  if (setjmp(png_jmpbuf(j->png))) return false;
  png_read_image(j->png, j->rows.data());
  png_read_end(j->png, nullptr);
  return true;
}

// Decodes `data` into `out_vec` (resized) or `out_ptr` (w*h bytes) when the header matches;
// `expect_w/h` < 0 means any size.
Status decode(const uint8_t* data, size_t size, const std::string& name, int expect_w, int expect_h,
              std::vector<uint8_t>* out_vec, uint8_t* out_ptr, int* out_w, int* out_h) {
  if (size < 8 || png_sig_cmp(data, 0, 8) != 0) {
    return fail(ErrorCode::InvalidArgument, name, ": not a PNG file (bad signature, ", size, " bytes)");
  }
  DecodeJob job;
  job.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &job.err, png_error_fn, png_warning_fn);
  if (!job.png) return fail(ErrorCode::OutOfMemory, name, ": cannot create a PNG decoder");
  job.info = png_create_info_struct(job.png);
  if (!job.info) return fail(ErrorCode::OutOfMemory, name, ": cannot create a PNG decoder");
  job.reader = MemReader{data, size, 0};
  if (!stage_header(&job)) return fail(ErrorCode::InvalidArgument, name, ": corrupt PNG header: ", job.err.message);
  if (job.ctype != PNG_COLOR_TYPE_GRAY || job.depth != 8) {
    return fail(ErrorCode::InvalidArgument, name, ": expected an 8-bit grayscale PNG, found ", job.depth, "-bit ",
                color_type_name(job.ctype));
  }
  if (job.interlace != PNG_INTERLACE_NONE) {
    return fail(ErrorCode::Unsupported, name, ": interlaced PNGs are not supported");
  }
  if (expect_w >= 0 && (job.w != expect_w || job.h != expect_h)) {
    return fail(ErrorCode::InvalidArgument, name, ": slice is ", job.w, " x ", job.h, " pixels, expected ",
                expect_w, " x ", expect_h, " like the first slice");
  }
  uint8_t* dst = out_ptr;
  if (out_vec) {
    // Refuse before allocating: a size beyond the host's memory, or more pixels than the file's bytes can
    // hold (zlib expands at most ~1032:1, and each row has a filter byte), i.e. a forged or truncated header.
    const uint64_t pixels = uint64_t(job.w) * uint64_t(job.h);
    const uint64_t avail = host_memory_available();
    if (pixels > avail) {
      return fail(ErrorCode::OutOfMemory, name, ": slice is ", job.w, " x ", job.h, " pixels (", format_gib(pixels),
                  "), more than the ", format_gib(avail), " of memory available");
    }
    if (pixels + uint64_t(job.h) > uint64_t(size) * 1032 + 4096) {
      return fail(ErrorCode::InvalidArgument, name, ": truncated PNG: its header says ", job.w, " x ", job.h,
                  " pixels, more than its ", size, " bytes can hold");
    }
    out_vec->resize(size_t(job.w) * job.h);
    dst = out_vec->data();
  }
  job.rows.resize(job.h);
  for (int y = 0; y < job.h; ++y) job.rows[y] = dst + size_t(y) * job.w;
  if (!stage_pixels(&job)) return fail(ErrorCode::InvalidArgument, name, ": corrupt PNG data: ", job.err.message);
  if (out_w) *out_w = job.w;
  if (out_h) *out_h = job.h;
  return ok_status();
}

Result<std::vector<uint8_t>> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) return fail(ErrorCode::Io, path, ": cannot open for reading");
  const std::streamsize n = f.tellg();
  std::vector<uint8_t> bytes(size_t(std::max<std::streamsize>(n, 0)));
  f.seekg(0);
  if (n > 0 && !f.read(reinterpret_cast<char*>(bytes.data()), n)) {
    return fail(ErrorCode::Io, path, ": read failed");
  }
  return bytes;
}

// Parses "0012", "-003"; rejects anything else.
std::optional<int> parse_slice_number(const std::string& stem) {
  if (stem.empty() || stem.size() > 9) return std::nullopt;
  int v = 0;
  const char* b = stem.data();
  const char* e = b + stem.size();
  auto [p, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || p != e) return std::nullopt;
  return v;
}

struct EncodeJob {
  png_structp png = nullptr;
  png_infop info = nullptr;
  PngErrorState err;
  ~EncodeJob() {
    if (png) png_destroy_write_struct(&png, info ? &info : nullptr);
  }
};

bool stage_encode(EncodeJob* j, FILE* f, int width, int height, int channels, const uint8_t* pixels) {
  if (setjmp(png_jmpbuf(j->png))) return false;
  png_init_io(j->png, f);
  png_set_IHDR(j->png, j->info, width, height, 8, channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(j->png, j->info);
  for (int y = 0; y < height; ++y) {
    png_write_row(j->png, const_cast<png_bytep>(pixels + size_t(y) * width * channels));
  }
  png_write_end(j->png, nullptr);
  return true;
}

Status write_png(const std::string& path, int width, int height, int channels, const uint8_t* pixels) {
  if (width <= 0 || height <= 0) return fail(ErrorCode::InvalidArgument, path, ": image size must be positive");
  return write_file_atomically(path, [&](FILE* f) -> Status {
    EncodeJob job;
    job.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &job.err, png_error_fn, png_warning_fn);
    if (!job.png) return fail(ErrorCode::OutOfMemory, path, ": cannot create a PNG encoder");
    job.info = png_create_info_struct(job.png);
    if (!job.info || !stage_encode(&job, f, width, height, channels, pixels)) {
      return fail(ErrorCode::Io, path, ": PNG write failed: ", job.err.message);
    }
    return ok_status();
  });
}

}  // namespace

Result<std::vector<SliceFile>> list_png_stack(const std::string& folder) {
  std::error_code ec;
  if (!fs::exists(folder, ec)) return fail(ErrorCode::NotFound, folder, ": no such folder");
  if (!fs::is_directory(folder, ec)) return fail(ErrorCode::InvalidArgument, folder, ": not a folder");
  std::vector<SliceFile> files;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const fs::path& p = entry.path();
    if (p.extension() != ".png") continue;
    auto n = parse_slice_number(p.stem().string());
    if (!n) {
      return fail(ErrorCode::InvalidArgument, p.string(),
                  ": slice file name is not a number (expected e.g. 0012.png or -003.png)");
    }
    files.push_back({*n, p.string()});
  }
  if (ec) return fail(ErrorCode::Io, folder, ": cannot list: ", ec.message());
  if (files.empty()) return fail(ErrorCode::InvalidArgument, folder, ": no .png slices in the folder");
  std::sort(files.begin(), files.end(), [](const SliceFile& a, const SliceFile& b) { return a.number < b.number; });
  if (files.size() >= 2) {
    const int stride = files[1].number - files[0].number;
    if (stride == 0) return fail(ErrorCode::InvalidArgument, files[1].path, ": duplicate slice number ", files[1].number);
    for (size_t i = 1; i < files.size(); ++i) {
      const int d = files[i].number - files[i - 1].number;
      if (d == 0) return fail(ErrorCode::InvalidArgument, files[i].path, ": duplicate slice number ", files[i].number);
      if (d != stride) {
        return fail(ErrorCode::InvalidArgument, folder, ": gap in slice numbering: after ", files[i - 1].path,
                    " expected slice ", files[i - 1].number + stride, " (stride ", stride, "), found ", files[i].path);
      }
    }
  }
  return files;
}

Result<PngSlice> decode_png_slice(const uint8_t* data, size_t size, const std::string& name) {
  PngSlice s;
  Status st = decode(data, size, name, -1, -1, &s.pixels, nullptr, &s.width, &s.height);
  if (!st) return st.error();
  return s;
}

Status decode_png_slice_into(const std::string& path, int expected_width, int expected_height, uint8_t* out) {
  auto bytes = read_file(path);
  if (!bytes) return bytes.error();
  return decode(bytes->data(), bytes->size(), path, expected_width, expected_height, nullptr, out, nullptr, nullptr);
}

Result<LabelVolume> load_png_stack(const PngStackDesc& desc, const ProgressFn& progress) {
  auto files = list_png_stack(desc.folder);
  if (!files) return files.error();
  const TissueTable& table = desc.tissues ? *desc.tissues : TissueTable::builtin();

  // The first slice fixes the size every other slice must have.
  auto first_bytes = read_file(files->front().path);
  if (!first_bytes) return first_bytes.error();
  auto first = decode_png_slice(first_bytes->data(), first_bytes->size(), files->front().path);
  if (!first) return first.error();

  double voxel_mm = 1.0;
  if (files->size() >= 2) {
    voxel_mm = double((*files)[1].number - (*files)[0].number);
    if (desc.voxel_mm && std::abs(*desc.voxel_mm - voxel_mm) > 1e-9) {
      return fail(ErrorCode::InvalidArgument, desc.folder, ": slice numbering gives ", voxel_mm,
                  " mm voxels but ", *desc.voxel_mm, " mm was asked for");
    }
  } else if (desc.voxel_mm) {
    voxel_mm = *desc.voxel_mm;
  }

  SliceStackGeometry g;
  g.width = first->width;
  g.height = first->height;
  g.slices = int(files->size());
  g.voxel_mm = voxel_mm;
  g.origin_mm = {0.0, 0.0, double(files->front().number)};

  std::array<bool, 256> known{};
  for (int v = 0; v < 256; ++v) known[v] = table.contains(uint8_t(v));

  const auto& list = *files;
  auto fill = [&](int k, uint8_t* out) -> Status {
    Status st = decode_png_slice_into(list[k].path, g.width, g.height, out);
    if (!st) return st;
    const size_t n = size_t(g.width) * g.height;
    for (size_t i = 0; i < n; ++i) {
      if (!known[out[i]]) {
        return fail(ErrorCode::InvalidArgument, list[k].path, ": pixel (x=", i % g.width, ", y=", i / g.width,
                    ") has value ", int(out[i]), ", which is not a label of the tissue table");
      }
    }
    return ok_status();
  };
  auto vol = LabelVolume::from_slices(g, fill, progress);
  if (!vol) return vol.error();
  vol->set_tissues(table);
  vol->set_metadata({"AustinMan PNG stack " + desc.folder,
                     "sonovox load_png_stack: " + std::to_string(list.size()) + " slices, " +
                         std::to_string(g.width) + "x" + std::to_string(g.height) + ", " +
                         std::to_string(voxel_mm) + " mm"});
  return std::move(vol).value();
}

Status write_png_gray(const std::string& path, int width, int height, const uint8_t* pixels) {
  return write_png(path, width, height, 1, pixels);
}

Status write_png_rgb(const std::string& path, int width, int height, const uint8_t* rgb) {
  return write_png(path, width, height, 3, rgb);
}

}  // namespace sonovox
