#pragma once
// glTF 2.0 rigs (tinygltf): .gltf (JSON, buffers embedded as data URIs or beside it) and .glb.
//
// Reading takes the first skin (joints, inverseBindMatrices) and, when present, the first mesh primitive
// that uses it (POSITION, NORMAL, JOINTS_0, WEIGHTS_0, indices). Every accessor is validated (type, component
// type, count, index range, finite values, weights summing to 1 within 1e-3, joint indices < joint count,
// a single skeleton root, no cycles) and an error names the accessor, node or joint index that is wrong.
// Joint limits, blend radii and the breathing description travel in node/skin "extras".
#include <cstdint>
#include <span>
#include <string>

#include "sonovox/result.h"
#include "sonovox/rig/skeleton.h"

namespace sonovox {

Result<Rig> load_rig(const std::string& path);
// The same from bytes already in memory (fuzzing, embedded assets). `glb` selects the binary container;
// `name` is used in error messages. External buffer URIs are refused (no file access).
Result<Rig> load_rig_from_memory(std::span<const uint8_t> bytes, bool glb, const std::string& name);

// Writes .glb or .gltf (by extension; .gltf embeds its buffers) atomically. The skin mesh, when present,
// goes with JOINTS_0/WEIGHTS_0.
Status save_rig(const Rig& rig, const std::string& path);

}  // namespace sonovox
