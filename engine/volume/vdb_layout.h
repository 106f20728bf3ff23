#pragma once
// Pre-flight check of a .vdb file before OpenVDB reads it (engine-internal).
//
// OpenVDB 10's reader trusts every length in a file: a string or metadata length, a compressed-block size
// or a leaf count read from the stream is allocated (and, for raw blocks, read into a fixed buffer) before
// anything is checked, so a few-KB forged file makes it allocate gigabytes, overrun a buffer or abort
// (findings 1 and 3 of tests/fuzz/fuzz_vdb, docs/RELIABILITY.md). check_vdb_layout walks the file as
// OpenVDB would — header, metadata, grid descriptors, and for the label grid its transform, tree topology
// and leaf buffers — reading only lengths, masks and block headers, and refuses anything that does not lie
// inside the file or does not match what the reader will expect.
#include <cstdint>
#include <string>

#include "sonovox/result.h"

namespace sonovox::volume_internal {

// `label_grid_type` is the grid type read_vdb accepts (LabelGrid::gridType()); the grid that read_vdb
// would read (named "labels", else the first) must have it, and is walked down to its leaf buffers.
Status check_vdb_layout(const std::string& path, uint64_t size, const std::string& label_grid_type);

}  // namespace sonovox::volume_internal
