#include "volume/vdb_layout.h"

#include <blosc.h>
#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cstring>
#include <vector>

// The layout walked here is OpenVDB 10's (io/Archive.cc, io/Compression.h, tree/RootNode.h,
// tree/InternalNode.h, tree/LeafNode.h, io/DelayedLoadMetadata.cc), format >= 222 with grid offsets, as
// write_vdb writes it:
//   file:   magic i64, format u32, library major/minor u32, has-offsets u8, 36-char UUID, MetaMap,
//           grid count i32, then per grid a descriptor: unique name, type, instance-parent strings and the
//           grid / block / end offsets (i64 each).
//   grid:   at the grid offset: compression flags u32, MetaMap, transform (map type name + its matrices),
//           topology (buffer count i32; root: background, tile and child counts u32, tiles, children; a
//           5-level internal node: child mask, value mask, compressed values, its children; a 4-level one
//           likewise; a leaf: its value mask); at the block offset, per leaf in tree order: value mask and
//           compressed values.
//   compressed values: metadata byte, 0-2 inactive values, an optional selection mask, then a data block
//           of (active count when mask-compressed, else all) values: i64 n, n <= 0: -n raw bytes; n > 0:
//           n blosc- or zip-compressed bytes.
// OpenVDB allocates and reads each of those sizes as found; the walk refuses a size that would run past
// its region, a raw block that is not exactly the buffer it is read into, and a blosc block whose header
// claims more compressed bytes than the block holds (blosc would read past the allocation). The
// compressed values of internal nodes are also decompressed here: RootNode::readTopology allocates each
// root child (a 270 KB 5-level node and all below it) before reading it and adds it to the tree only
// after, so a payload that fails to decompress there throws and leaks the child (fuzz_vdb ran out of
// memory this way after 155,000 inputs). Leaf payloads are not: a failing leaf is already in the tree,
// which frees it.

namespace sonovox::volume_internal {

namespace {

constexpr uint32_t kCompressZip = 0x1, kCompressActiveMask = 0x2, kCompressBlosc = 0x4;
constexpr uint64_t kRootChildDim = 4096;  // voxels per side of a 5-4-3 root child
constexpr uint32_t kWindow = 1 << 16;
constexpr uint32_t kNewestFormat = 224;  // OPENVDB_FILE_VERSION of OpenVDB 10

struct Refused {
  Error error;
};

// Reads a file through a 64 KiB window at an explicit position (cheap skips over compressed data).
class Window {
 public:
  explicit Window(const std::string& path) : fd_(::open(path.c_str(), O_RDONLY | O_CLOEXEC)), buf_(kWindow) {}
  ~Window() {
    if (fd_ >= 0) ::close(fd_);
  }
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;
  bool good() const { return fd_ >= 0; }
  // Copies n bytes of any size at `at`, past the window.
  bool read_direct(uint64_t at, void* dst, size_t n) { return ::pread(fd_, dst, n, off_t(at)) == ssize_t(n); }
  // Copies n bytes at `at`; false when the file ends first.
  bool read(uint64_t at, void* dst, size_t n) {
    if (n > buf_.size()) return false;
    if (at < at_ || at + n > at_ + len_) {
      const ssize_t got = ::pread(fd_, buf_.data(), buf_.size(), off_t(at));
      if (got < 0) return false;
      at_ = at;
      len_ = uint64_t(got);
      if (n > len_) return false;
    }
    std::memcpy(dst, buf_.data() + (at - at_), n);
    return true;
  }

 private:
  int fd_;
  std::vector<char> buf_;
  uint64_t at_ = 0, len_ = 0;
};

// Value sizes of OpenVDB's registered fixed-size metadata types (openvdb/Metadata.h); -1 for the others.
int fixed_metadata_size(const std::string& type) {
  static const std::pair<const char*, int> kSizes[] = {
      {"bool", 1},    {"int32", 4},  {"int64", 8},  {"float", 4},  {"double", 8}, {"vec2i", 8},
      {"vec2s", 8},   {"vec2d", 16}, {"vec3i", 12}, {"vec3s", 12}, {"vec3d", 24}, {"vec4i", 16},
      {"vec4s", 16},  {"vec4d", 32}, {"mat4s", 64}, {"mat4d", 128}};
  for (const auto& [name, bytes] : kSizes)
    if (type == name) return bytes;
  return -1;
}

// Bytes a transform map of each registered linear type reads (openvdb/math/Maps.h read()).
int map_bytes(const std::string& type) {
  static const std::pair<const char*, int> kMaps[] = {
      {"AffineMap", 128},          {"UnitaryMap", 128}, {"ScaleMap", 120}, {"UniformScaleMap", 120},
      {"ScaleTranslateMap", 144}, {"UniformScaleTranslateMap", 144}, {"TranslationMap", 24}};
  for (const auto& [name, bytes] : kMaps)
    if (type == name) return bytes;
  return -1;
}

std::string base_grid_name(const std::string& unique) { return unique.substr(0, unique.find('\x1e')); }

std::string strip_half_suffix(std::string type) {
  const std::string suffix = "_HalfFloat";
  if (type.size() > suffix.size() && type.compare(type.size() - suffix.size(), suffix.size(), suffix) == 0) {
    type.resize(type.size() - suffix.size());
  }
  return type;
}

class Walker {
 public:
  Walker(const std::string& path, uint64_t size) : path_(path), size_(size), limit_(size), in_(path) {}

  Status run(const std::string& label_type) {
    if (!in_.good()) return fail(ErrorCode::Io, path_, ": cannot open for reading");
    try {
      walk(label_type);
    } catch (const Refused& r) {
      return r.error;
    }
    return ok_status();
  }

 private:
  struct GridEntry {
    std::string name, type, parent;
    int64_t grid_pos = 0, block_pos = 0, end_pos = 0;
  };

  template <class... Parts>
  [[noreturn]] void refuse(ErrorCode code, const Parts&... parts) {
    throw Refused{fail(code, path_, ": ", parts...)};
  }
  [[noreturn]] void truncated(const char* what, uint64_t at) {
    refuse(ErrorCode::InvalidArgument, "not a readable .vdb file: ", what, " at byte ", at,
           " is truncated or out of range");
  }
  [[noreturn]] void too_long(const char* what, uint64_t at, uint64_t len) {
    if (limit_ == size_) {
      refuse(ErrorCode::InvalidArgument, "not a readable .vdb file: ", what, " at byte ", at, " claims ", len,
             " bytes, more than the file's ", size_, " bytes");
    }
    refuse(ErrorCode::InvalidArgument, "not a readable .vdb file: ", what, " at byte ", at, " claims ", len,
           " bytes, more than the ", limit_ - std::min(limit_, pos_), " bytes left before byte ", limit_);
  }

  void bytes(void* dst, size_t n, const char* what) {
    if (pos_ + n > limit_ || !in_.read(pos_, dst, n)) truncated(what, pos_);
    pos_ += n;
  }
  template <class T>
  T get(const char* what) {
    T v{};
    bytes(&v, sizeof v, what);
    return v;
  }
  void skip(uint64_t n, const char* what, uint64_t at) {
    if (n > limit_ - std::min(limit_, pos_)) too_long(what, at, n);
    pos_ += n;
  }
  // A u32-length-prefixed string; returns at most `keep` bytes of it (the rest is skipped).
  std::string string(const char* what, uint32_t keep) {
    const uint64_t at = pos_;
    const uint32_t n = get<uint32_t>(what);
    if (n > limit_ - pos_) too_long(what, at, n);
    std::string s(std::min(n, keep), '\0');
    if (!s.empty()) bytes(s.data(), s.size(), what);
    pos_ = at + 4 + n;
    return s;
  }
  // A node mask of `n_bytes` bytes; returns its number of set bits and keeps the bits when `out` is given.
  uint32_t mask(uint32_t n_bytes, const char* what, std::vector<uint64_t>* out = nullptr) {
    std::array<uint64_t, 512> words;  // only the first n_bytes are read and counted
    bytes(words.data(), n_bytes, what);
    uint32_t on = 0;
    for (uint32_t i = 0; i < n_bytes / 8; ++i) on += uint32_t(std::popcount(words[i]));
    if (out) out->assign(words.begin(), words.begin() + n_bytes / 8);
    return on;
  }

  void walk(const std::string& label_type);
  void metamap(const char* what);
  void delayed_load_metadata(uint32_t value_size, uint64_t at);
  void blosc_header(uint64_t block_bytes, uint64_t at, const char* what);
  void grid(const GridEntry& g);
  void internal_node(int level);
  void compressed_values(uint32_t dest_count, uint32_t on_count, const char* what, bool verify = false);
  void decompresses(uint64_t at, uint64_t block_bytes, uint64_t want, const char* what);

  std::string path_;
  uint64_t size_, limit_, pos_ = 0;
  Window in_;
  uint32_t compression_ = 0;
  std::vector<uint32_t> leaf_on_;  // active voxels per leaf, in tree order
  std::vector<char> packed_, unpacked_;
};

void Walker::walk(const std::string& label_type) {
  if (get<int64_t>("the VDB magic number") != int64_t(0x56444220)) truncated("the VDB magic number", 0);
  const uint32_t version = get<uint32_t>("the header");
  get<uint32_t>("the header");
  get<uint32_t>("the header");
  const uint8_t has_offsets = get<uint8_t>("the header");
  // OpenVDB 10 writes and reads format 224; it reads newer numbers with a warning, as if they were 224.
  if (version < 222 || version > kNewestFormat || !has_offsets) {
    refuse(ErrorCode::Unsupported, ".vdb file format version ", version, has_offsets ? "" : " without grid offsets",
           " is not supported (sonovox reads versions 222 to ", kNewestFormat, " with grid offsets)");
  }
  // OpenVDB parses the UUID as text (boost's operator>>, which skips white space and stops at the first
  // character that does not fit), so anything but the canonical 36 characters shifts every offset after it.
  char uuid[36];
  bytes(uuid, 36, "the UUID");
  for (int i = 0; i < 36; ++i) {
    const bool dash = i == 8 || i == 13 || i == 18 || i == 23;
    if (dash ? uuid[i] != '-' : !std::isxdigit(static_cast<unsigned char>(uuid[i]))) {
      refuse(ErrorCode::InvalidArgument, "not a readable .vdb file: the UUID at byte 25 is not 36 canonical "
             "characters (byte ", 25 + i, ")");
    }
  }
  metamap("the file metadata");
  const uint64_t count_at = pos_;
  const int32_t count = get<int32_t>("the grid count");
  if (count < 0 || uint64_t(count) * 36 > size_ - pos_) truncated("the grid count", count_at);
  std::vector<GridEntry> grids;
  for (int32_t i = 0; i < count; ++i) {
    GridEntry g;
    g.name = string("a grid descriptor string", 256);
    g.type = strip_half_suffix(string("a grid descriptor string", 256));
    g.parent = string("a grid descriptor string", 256);
    const uint64_t offsets_at = pos_;
    g.grid_pos = get<int64_t>("grid offsets");
    g.block_pos = get<int64_t>("grid offsets");
    g.end_pos = get<int64_t>("grid offsets");
    if (g.grid_pos < int64_t(pos_) || g.block_pos < g.grid_pos || g.end_pos < g.block_pos ||
        uint64_t(g.end_pos) > size_) {
      truncated("grid offsets", offsets_at);
    }
    pos_ = uint64_t(g.end_pos);
    grids.push_back(std::move(g));
  }
  if (grids.empty()) return;  // read_vdb names an empty file itself
  // The grid read_vdb reads: "labels" if there is one, else the first.
  auto chosen = std::find_if(grids.begin(), grids.end(), [](const GridEntry& g) { return base_grid_name(g.name) == "labels"; });
  if (chosen == grids.end()) chosen = grids.begin();
  if (chosen->type != label_type) {
    refuse(ErrorCode::InvalidArgument, "grid '", base_grid_name(chosen->name), "' has type '", chosen->type,
           "', expected a uint8 label grid ('", label_type, "')");
  }
  for (const GridEntry& g : grids) {
    pos_ = uint64_t(g.grid_pos);
    limit_ = uint64_t(g.block_pos);
    compression_ = get<uint32_t>("grid compression flags");
    metamap("grid metadata");
    if (&g == &*chosen && g.parent.empty()) grid(g);
    limit_ = size_;
  }
}

void Walker::metamap(const char* what) {
  const uint64_t at = pos_;
  const uint32_t count = get<uint32_t>(what);
  if (uint64_t(count) * 12 > limit_ - pos_) too_long(what, at, uint64_t(count) * 12);  // 3 lengths each
  for (uint32_t i = 0; i < count; ++i) {
    string(what, 0);  // the name
    const uint64_t type_at = pos_;
    const std::string type = string(what, 64);
    const uint64_t value_at = pos_;
    const uint32_t value_size = get<uint32_t>(what);
    // OpenVDB reads a registered fixed-size type's own size, not the size written before it: a mismatch
    // would desynchronise the rest of the stream (and the lengths read next).
    if (const int want = fixed_metadata_size(type); want >= 0 && value_size != uint32_t(want)) {
      refuse(ErrorCode::InvalidArgument, "not a readable .vdb file: ", what, " entry ", i, " of type '", type,
             "' at byte ", type_at, " has ", value_size, " bytes, expected ", want);
    }
    if (value_size > limit_ - pos_) too_long(what, value_at, value_size);
    const uint64_t end = pos_ + value_size;
    if (type == "__delayedload") delayed_load_metadata(value_size, value_at);
    pos_ = end;
  }
}

// io::DelayedLoadMetadata::readValue: leaf count u32, then the per-leaf mask bytes (i8) and compressed
// sizes (i64), each as a u32 byte count (0: raw, 0xffffffff: absent for the sizes) and a blosc block.
// It resizes both arrays to the count and decompresses into them, so both must fit the entry.
void Walker::delayed_load_metadata(uint32_t value_size, uint64_t at) {
  if (value_size == 0) return;
  const uint64_t saved_limit = limit_;
  limit_ = pos_ + value_size;
  const char* what = "the delayed-load metadata";
  const uint32_t leaves = get<uint32_t>(what);
  if (uint64_t(leaves) * 64 > size_) too_long(what, at, uint64_t(leaves) * 64);  // a leaf takes >= 64 bytes
  for (const uint64_t item : {uint64_t(1), uint64_t(8)}) {
    const uint64_t block_at = pos_;
    const uint32_t n = get<uint32_t>(what);
    if (item == 8 && n == 0xffffffffu) break;
    if (n == 0) {
      skip(uint64_t(leaves) * item, what, block_at);
      continue;
    }
    if (n > limit_ - pos_) too_long(what, block_at, n);
    blosc_header(n, pos_, what);
    uint32_t nbytes = 0;
    in_.read(pos_ + 4, &nbytes, 4);
    if (nbytes != uint64_t(leaves) * item) {
      refuse(ErrorCode::InvalidArgument, "not a readable .vdb file: ", what, " at byte ", block_at, " holds ",
             nbytes, " bytes for ", leaves, " leaves");
    }
    pos_ += n;
  }
  limit_ = saved_limit;
}

// A blosc block of `block_bytes` bytes at `at`: its 16-byte header's compressed size (bytes 12-15) must not
// exceed the block, or blosc reads past the buffer OpenVDB allocated for it.
void Walker::blosc_header(uint64_t block_bytes, uint64_t at, const char* what) {
  uint32_t header[4] = {};
  if (block_bytes < 16 || !in_.read(at, header, 16)) truncated(what, at);
  if (header[3] > block_bytes) {
    refuse(ErrorCode::InvalidArgument, "not a readable .vdb file: ", what, " at byte ", at,
           ": a compressed block of ", block_bytes, " bytes claims ", header[3]);
  }
}

void Walker::grid(const GridEntry& g) {
  const uint64_t map_at = pos_;
  const std::string map = string("the grid transform", 64);
  const int map_size = map_bytes(map);
  if (map == "NonlinearFrustumMap") refuse(ErrorCode::Unsupported, "grid transform must be linear with uniform voxels");
  if (map_size < 0) {
    refuse(ErrorCode::InvalidArgument, "not a readable .vdb file: unknown transform map type '", map, "' at byte ", map_at);
  }
  skip(uint64_t(map_size), "the grid transform", map_at);
  get<int32_t>("the tree topology");  // buffer count (always 1)
  get<uint8_t>("the tree background");
  const uint64_t counts_at = pos_;
  const uint32_t tiles = get<uint32_t>("the root node"), children = get<uint32_t>("the root node");
  if (uint64_t(tiles) * 14 + uint64_t(children) * 12 > limit_ - pos_) {
    too_long("the root node's tile and child counts", counts_at, uint64_t(tiles) * 14 + uint64_t(children) * 12);
  }
  leaf_on_.clear();
  if (tiles || children) {
    skip(uint64_t(tiles) * 14, "the root tiles", pos_);  // origin i32x3, value, active flag
    std::array<int32_t, 3> prev{};
    for (uint32_t c = 0; c < children; ++c) {
      const uint64_t at = pos_;
      std::array<int32_t, 3> origin{};
      bytes(origin.data(), 12, "a root child origin");
      // OpenVDB files its children by origin; one out of order or repeated would replace (and leak) an
      // earlier one, and one off the 4096-voxel lattice would not be where its key says.
      for (int32_t v : origin) {
        if (v % int32_t(kRootChildDim) != 0) {
          refuse(ErrorCode::InvalidArgument, "not a readable .vdb file: root child origin at byte ", at, " (",
                 origin[0], ",", origin[1], ",", origin[2], ") is not a multiple of ", kRootChildDim);
        }
      }
      if (c > 0 && !(prev < origin)) {
        refuse(ErrorCode::InvalidArgument, "not a readable .vdb file: root child origin at byte ", at,
               " is out of order or repeated");
      }
      prev = origin;
      internal_node(5);
    }
  }
  if (pos_ != uint64_t(g.block_pos)) {
    refuse(ErrorCode::InvalidArgument, "not a readable .vdb file: the tree topology ends at byte ", pos_,
           ", not at the leaf data's offset ", g.block_pos);
  }
  limit_ = uint64_t(g.end_pos);
  for (size_t i = 0; i < leaf_on_.size(); ++i) {
    const uint64_t at = pos_;
    if (mask(64, "a leaf buffer's value mask") != leaf_on_[i]) {
      refuse(ErrorCode::InvalidArgument, "not a readable .vdb file: the value mask of leaf ", i, " at byte ", at,
             " differs from the tree topology's");
    }
    compressed_values(512, leaf_on_[i], "leaf values");
  }
}

// An internal node of log2 size 5 (32^3 children of 4-nodes) or 4 (16^3 leaves of 8^3 voxels).
void Walker::internal_node(int level) {
  const uint32_t mask_bytes = level == 5 ? 4096 : 512;
  std::vector<uint64_t> child_mask;
  mask(mask_bytes, "an internal node's child mask", &child_mask);
  const uint32_t value_on = mask(mask_bytes, "an internal node's value mask");
  compressed_values(mask_bytes * 8, value_on, "internal node values", /*verify=*/true);
  for (uint64_t word : child_mask) {
    for (; word; word &= word - 1) {
      if (level == 5) {
        internal_node(4);
      } else {
        leaf_on_.push_back(mask(64, "a leaf's value mask"));
      }
    }
  }
}

// io::readCompressedValues for 1-byte values: `dest_count` values of which `on_count` are active.
void Walker::compressed_values(uint32_t dest_count, uint32_t on_count, const char* what, bool verify) {
  const uint64_t at = pos_;
  const int8_t meta = get<int8_t>(what);
  if (meta == 2 || meta == 4 || meta == 5) skip(meta == 5 ? 2 : 1, what, at);  // inactive values
  if (meta == 3 || meta == 4 || meta == 5) skip(dest_count / 8, what, at);     // selection mask
  const bool masked = (compression_ & kCompressActiveMask) && meta != 6;
  const uint64_t want = masked ? on_count : dest_count;
  const uint64_t block_at = pos_;
  if (!(compression_ & (kCompressBlosc | kCompressZip))) {
    skip(want, what, block_at);
    return;
  }
  const int64_t n = get<int64_t>(what);
  if (n <= 0) {
    // Raw: OpenVDB reads -n bytes into its `want`-byte buffer before comparing the two.
    const uint64_t raw = n == 0 ? 0 : uint64_t(-(n + 1)) + 1;
    if (raw != want) {
      refuse(ErrorCode::InvalidArgument, "not a readable .vdb file: ", what, " at byte ", block_at, " hold ", raw,
             " raw bytes where ", want, " are expected");
    }
    skip(want, what, block_at);
    return;
  }
  if (uint64_t(n) > limit_ - pos_) too_long(what, block_at, uint64_t(n));
  if (compression_ & kCompressBlosc) blosc_header(uint64_t(n), pos_, what);
  if (verify) decompresses(pos_, uint64_t(n), want, what);
  pos_ += uint64_t(n);
}

// The block decompresses to exactly `want` bytes, as io::bloscFromStream / unzipFromStream require.
void Walker::decompresses(uint64_t at, uint64_t block_bytes, uint64_t want, const char* what) {
  packed_.resize(block_bytes);
  unpacked_.resize(std::max<uint64_t>(want, 1));
  if (!in_.read_direct(at, packed_.data(), block_bytes)) truncated(what, at);
  bool ok = false;
  if (compression_ & kCompressBlosc) {
    ok = blosc_decompress_ctx(packed_.data(), unpacked_.data(), want, 1) == int(want);
  } else {
    uLongf got = uLongf(want);
    ok = uncompress(reinterpret_cast<Bytef*>(unpacked_.data()), &got, reinterpret_cast<const Bytef*>(packed_.data()),
                    uLong(block_bytes)) == Z_OK && got == want;
  }
  if (!ok) {
    refuse(ErrorCode::InvalidArgument, "not a readable .vdb file: ", what, " at byte ", at, ": ", block_bytes,
           (compression_ & kCompressBlosc) ? " blosc" : " zip", "-compressed bytes do not decompress to the ", want,
           " expected");
  }
}

}  // namespace

Status check_vdb_layout(const std::string& path, uint64_t size, const std::string& label_grid_type) {
  return Walker(path, size).run(label_grid_type);
}

}  // namespace sonovox::volume_internal
