#pragma once
// C++ view of shaders/render_shared.h with its std430 layout checks (the rules: sonovox/gpu/shared.h).
#include "sonovox/gpu/shared.h"
#include "render_shared.h"
#include "rig_shared.h"  // the posed skin draws as it is

namespace sonovox::gpu::shader {

// --- render ---
SVX_STD430(RenderVertexGpu, 32, 16, normal, 16);
SVX_STD430(RenderFrameUbo, 112, 16, eye_mm, 64, fill_dir, 96);
SVX_STD430(RenderDrawPush, 96, 16, color, 64, params, 80);
// The rig's posed skin (GpuSkinner::posed_vertices) draws as it is: same layout as RenderVertexGpu.
static_assert(sizeof(SkinVertexGpu) == sizeof(RenderVertexGpu) &&
                  offsetof(SkinVertexGpu, normal) == offsetof(RenderVertexGpu, normal),
              "SkinVertexGpu and RenderVertexGpu must share one layout");
// --- end render ---

}  // namespace sonovox::gpu::shader
