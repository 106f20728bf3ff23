#include "sonovox/volume/vdb_io.h"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <openvdb/io/File.h>

#include "core/atomic_file.h"
#include "volume/label_grid.h"

namespace sonovox {

namespace {
constexpr const char* kMetaTissues = "sonovox_tissues_tsv";
constexpr const char* kMetaSource = "sonovox_source";
constexpr const char* kMetaProvenance = "sonovox_provenance";
constexpr const char* kMetaVoxelMm = "sonovox_voxel_mm";
constexpr const char* kMetaFormat = "sonovox_format";
constexpr int kFormatVersion = 1;

// OpenVDB's reader allocates every length-prefixed metadata string before reading it, so a few-KB file
// with a forged length makes it allocate gigabytes (found by tests/fuzz/fuzz_vdb). Before handing a file to
// OpenVDB, walk its header, file metadata, grid descriptors and each grid's metadata and check that every
// length and offset lies inside the file. Layout (OpenVDB io/Archive.cc, format >= 222 with grid offsets,
// what write_vdb writes): magic i64, version u32, library major/minor u32, has-offsets u8, 36-char UUID,
// MetaMap, grid count i32, then per grid: name, type, instance-parent strings, grid/block/end offsets i64;
// at the grid offset: compression u32, MetaMap. MetaMap: count u32, then (name, type name, u32 size + value).
class LayoutReader {
 public:
  LayoutReader(const std::string& path, uint64_t size) : in_(path, std::ios::binary), size_(size) {}
  bool good() const { return bool(in_); }
  uint64_t pos() { return uint64_t(in_.tellg()); }
  bool seek(uint64_t at) {
    if (at > size_) return false;
    in_.seekg(std::streamoff(at));
    return bool(in_);
  }
  template <class T>
  bool read(T& v) {
    in_.read(reinterpret_cast<char*>(&v), sizeof v);
    return bool(in_);
  }
  // Reads a u32-length-prefixed string of at most `max` bytes (longer ones are skipped and left empty).
  bool read_string(std::string& out, uint32_t max, uint64_t& bad_len) {
    uint32_t n = 0;
    if (!read(n)) return false;
    if (uint64_t(n) > size_ - pos()) {
      bad_len = n;
      return false;
    }
    if (n > max) return seek(pos() + n);
    out.resize(n);
    if (n) in_.read(out.data(), n);
    return bool(in_);
  }
  // Skips a u32-length-prefixed block; false when the length runs past the end of the file.
  bool skip_sized(uint64_t& bad_len) {
    uint32_t n = 0;
    if (!read(n)) return false;
    if (uint64_t(n) > size_ - pos()) {
      bad_len = n;
      return false;
    }
    return seek(pos() + n);
  }

 private:
  std::ifstream in_;
  uint64_t size_;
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

Status check_vdb_layout(const std::string& path, uint64_t size) {
  LayoutReader r(path, size);
  auto broken = [&](const char* what, uint64_t at, uint64_t len = 0) {
    if (len) {
      return fail(ErrorCode::InvalidArgument, path, ": not a readable .vdb file: ", what, " at byte ", at,
                  " claims ", len, " bytes, more than the file's ", size, " bytes");
    }
    return fail(ErrorCode::InvalidArgument, path, ": not a readable .vdb file: ", what, " at byte ", at,
                " is truncated or out of range");
  };
  if (!r.good()) return fail(ErrorCode::Io, path, ": cannot open for reading");
  int64_t magic = 0;
  uint32_t version = 0, lib_major = 0, lib_minor = 0;
  uint8_t has_offsets = 0;
  if (!r.read(magic) || magic != int64_t(0x56444220)) return broken("the VDB magic number", 0);
  if (!r.read(version) || !r.read(lib_major) || !r.read(lib_minor) || !r.read(has_offsets)) {
    return broken("the header", 8);
  }
  if (version < 222 || !has_offsets) {
    return fail(ErrorCode::Unsupported, path, ": .vdb file format version ", version,
                has_offsets ? "" : " without grid offsets", " is not supported (sonovox writes version >= 222)");
  }
  if (!r.seek(r.pos() + 36)) return broken("the UUID", 25);
  auto check_metamap = [&](const char* what) -> Status {
    const uint64_t at = r.pos();
    uint32_t count = 0;
    if (!r.read(count)) return broken(what, at);
    // Each entry takes at least 12 bytes (three lengths).
    if (uint64_t(count) * 12 > size - r.pos()) return broken(what, at, uint64_t(count) * 12);
    for (uint32_t i = 0; i < count; ++i) {
      const uint64_t p = r.pos();
      uint64_t len = 0;
      if (!r.skip_sized(len)) return broken(what, p, len);  // the name
      std::string type;
      const uint64_t tp = r.pos();
      if (!r.read_string(type, 64, len)) return broken(what, tp, len);
      const uint64_t vp = r.pos();
      uint32_t value_size = 0;
      if (!r.read(value_size)) return broken(what, vp);
      // OpenVDB reads a registered fixed-size type's own size, not the size written before it: a mismatch
      // would desynchronise the rest of the stream (and the lengths read next).
      if (const int want = fixed_metadata_size(type); want >= 0 && value_size != uint32_t(want)) {
        return fail(ErrorCode::InvalidArgument, path, ": not a readable .vdb file: ", what, " entry ", i,
                    " of type '", type, "' at byte ", tp, " has ", value_size, " bytes, expected ", want);
      }
      if (uint64_t(value_size) > size - r.pos()) return broken(what, vp, value_size);
      if (!r.seek(r.pos() + value_size)) return broken(what, vp);
    }
    return ok_status();
  };
  if (Status st = check_metamap("the file metadata"); !st) return st;
  int32_t grids = 0;
  const uint64_t count_at = r.pos();
  if (!r.read(grids) || grids < 0 || uint64_t(grids) * 36 > size - r.pos()) return broken("the grid count", count_at);
  uint64_t desc_at = r.pos();
  for (int32_t g = 0; g < grids; ++g) {
    if (!r.seek(desc_at)) return broken("a grid descriptor", desc_at);
    for (int part = 0; part < 3; ++part) {  // unique name, type, instance parent
      const uint64_t p = r.pos();
      uint64_t len = 0;
      if (!r.skip_sized(len)) return broken("a grid descriptor string", p, len);
    }
    int64_t grid_pos = 0, block_pos = 0, end_pos = 0;
    const uint64_t offsets_at = r.pos();
    if (!r.read(grid_pos) || !r.read(block_pos) || !r.read(end_pos)) return broken("grid offsets", offsets_at);
    if (grid_pos < int64_t(r.pos()) || block_pos < grid_pos || end_pos < block_pos || uint64_t(end_pos) > size) {
      return broken("grid offsets", offsets_at);
    }
    uint32_t compression = 0;
    if (!r.seek(uint64_t(grid_pos)) || !r.read(compression)) return broken("grid compression flags", uint64_t(grid_pos));
    if (Status st = check_metamap("grid metadata"); !st) return st;
    desc_at = uint64_t(end_pos);
  }
  return ok_status();
}
}  // namespace

Status write_vdb(const LabelVolume& volume, const std::string& path) {
  volume_internal::ensure_openvdb();
  // Shallow copy so that metadata added for the file does not touch the caller's grid.
  LabelGrid::Ptr grid = volume.impl().grid->copy();
  grid->setName("labels");
  grid->insertMeta(kMetaTissues, openvdb::StringMetadata(volume.tissues().to_tsv()));
  grid->insertMeta(kMetaSource, openvdb::StringMetadata(volume.metadata().source));
  grid->insertMeta(kMetaProvenance, openvdb::StringMetadata(volume.metadata().provenance));
  grid->insertMeta(kMetaVoxelMm, openvdb::DoubleMetadata(volume.voxel_mm()));
  grid->insertMeta(kMetaFormat, openvdb::Int32Metadata(kFormatVersion));
  const std::string tmp = temp_path_beside(path);
  try {
    openvdb::io::File file(tmp);
    file.setCompression(openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
    openvdb::GridPtrVec grids{grid};
    file.write(grids);
    file.close();
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    return fail(ErrorCode::Io, path, ": cannot write .vdb: ", e.what());
  }
  return commit_temp_file(tmp, path);
}

Result<LabelVolume> read_vdb(const std::string& path) {
  volume_internal::ensure_openvdb();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return fail(ErrorCode::NotFound, path, ": no such file");
  if (std::filesystem::file_size(path, ec) == 0) return fail(ErrorCode::InvalidArgument, path, ": empty file (0 bytes), not a .vdb");
  if (Status st = check_vdb_layout(path, std::filesystem::file_size(path, ec)); !st) return st.error();
  openvdb::GridBase::Ptr base;
  try {
    openvdb::io::File file(path);
    file.open(/*delayLoad=*/false);
    auto names = file.beginName();
    if (names == file.endName()) return fail(ErrorCode::InvalidArgument, path, ": the .vdb holds no grid");
    const std::string first = names.gridName();
    base = file.hasGrid("labels") ? file.readGrid("labels") : file.readGrid(first);
    file.close();
  } catch (const std::exception& e) {
    return fail(ErrorCode::InvalidArgument, path, ": not a readable .vdb file: ", e.what());
  }
  auto grid = openvdb::gridPtrCast<LabelGrid>(base);
  if (!grid) {
    return fail(ErrorCode::InvalidArgument, path, ": grid '", base->getName(), "' has type '", base->type(),
                "', expected a uint8 label grid ('", LabelGrid::gridType(), "')");
  }
  if (!grid->transform().isLinear() || !grid->hasUniformVoxels()) {
    return fail(ErrorCode::Unsupported, path, ": grid transform must be linear with uniform voxels");
  }
  TissueTable table = TissueTable::builtin();
  if (auto meta = grid->getMetadata<openvdb::StringMetadata>(kMetaTissues)) {
    auto parsed = TissueTable::parse(meta->value(), path + " (tissue table metadata)");
    if (!parsed) return parsed.error();
    table = std::move(parsed).value();
  }
  VolumeMetadata vm;
  if (auto m = grid->getMetadata<openvdb::StringMetadata>(kMetaSource)) vm.source = m->value();
  if (auto m = grid->getMetadata<openvdb::StringMetadata>(kMetaProvenance)) vm.provenance = m->value();
  if (vm.source.empty()) vm.source = path;
  for (const char* key : {kMetaTissues, kMetaSource, kMetaProvenance, kMetaVoxelMm, kMetaFormat}) grid->removeMeta(key);
  return volume_internal::adopt(std::move(grid), std::move(table), std::move(vm));
}

}  // namespace sonovox
