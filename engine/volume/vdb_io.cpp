#include "sonovox/volume/vdb_io.h"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <openvdb/io/File.h>

#include "sonovox/atomic_file.h"
#include "volume/label_grid.h"
#include "volume/vdb_layout.h"

namespace sonovox {

namespace {
constexpr const char* kMetaTissues = "sonovox_tissues_tsv";
constexpr const char* kMetaSource = "sonovox_source";
constexpr const char* kMetaProvenance = "sonovox_provenance";
constexpr const char* kMetaVoxelMm = "sonovox_voxel_mm";
constexpr const char* kMetaFormat = "sonovox_format";
constexpr int kFormatVersion = 1;

}  // namespace

Status write_vdb(const LabelVolume& volume, const std::string& path) {
  volume_internal::ensure_openvdb();
  // Shallow copy so that metadata added for the file does not touch the caller's grid.
  LabelGrid::Ptr grid = volume_internal::GridAccess::of(volume).grid->copy();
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
  if (std::filesystem::file_size(path, ec) == 0) {
    return fail(ErrorCode::InvalidArgument, path, ": empty file (0 bytes), not a .vdb");
  }
  const uint64_t size = std::filesystem::file_size(path, ec);
  SVX_TRY(volume_internal::check_vdb_layout(path, size, LabelGrid::gridType()));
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
