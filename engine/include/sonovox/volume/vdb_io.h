#pragma once
// .vdb files of a LabelVolume: one uint8 grid named "labels" with metadata — voxel size (mm), the tissue
// table (TSV text), source and provenance.
#include <string>

#include "sonovox/result.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

// Writes atomically (temporary + rename): on failure the target is untouched.
Status write_vdb(const LabelVolume& volume, const std::string& path);
// Reads a file written by write_vdb; refuses other grid types and files without our metadata, naming
// what was found.
Result<LabelVolume> read_vdb(const std::string& path);

}  // namespace sonovox
