#pragma once
// C++ view of shaders/mesh_shared.h with its std430 layout checks (the rules: sonovox/gpu/shared.h).
#include "sonovox/gpu/shared.h"
#include "mesh_shared.h"

namespace sonovox::gpu::shader {

// --- mesh ---
SVX_STD430(McPush, 80, 16, dispatch, 0, first, 16, total, 20, vertex_offset, 24, triangle_offset, 28,
           origin_voxel, 32, outputs, 48, triangles, 64);
static_assert(offsetof(McPush, dispatch) == 0);
// --- end mesh ---

}  // namespace sonovox::gpu::shader
