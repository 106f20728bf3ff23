#pragma once
// Mesh export: glTF 2.0 binary (.glb, one mesh node per layer named after its tissue, with a material of
// its colour) and binary PLY (all layers in one file, per-vertex colour). Coordinates in mm in the body's
// world frame. Written through a temporary file and renamed: a failure leaves nothing half-written.
// The readers exist for round-trip tests and tools.
#include <string>

#include "sonovox/mesh/surface_mesh.h"
#include "sonovox/result.h"

namespace sonovox {

Status write_glb(const MeshSet& set, const std::string& path);
Result<MeshSet> read_glb(const std::string& path);

// PLY: every layer's vertices and triangles concatenated; `label` per vertex keeps the layer.
Status write_ply(const MeshSet& set, const std::string& path);
Result<MeshSet> read_ply(const std::string& path);

// By extension (.glb or .ply, case-insensitive); InvalidArgument naming the path otherwise.
Status write_mesh(const MeshSet& set, const std::string& path);

}  // namespace sonovox
