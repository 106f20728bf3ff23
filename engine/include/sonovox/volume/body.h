#pragma once
// Opens a body from a command-line style spec: "phantom" or "phantom:VOXEL_MM" (the built-in phantom),
// a folder of PNG label slices, or a .vdb file written by sonovox.
#include <string>

#include "sonovox/result.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

Result<LabelVolume> load_body(const std::string& spec, const ProgressFn& progress = {});

}  // namespace sonovox
