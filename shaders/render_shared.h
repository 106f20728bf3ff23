// The render stage's GPU structs and constants (the 3D view), shared between its shaders (GLSL) and
// engine/render (engine/render/render_layout.h static_asserts their std430 layout). Apart from
// shaders/sonovox_shared.h so a change here rebuilds only this stage.
#ifndef SONOVOX_RENDER_SHARED_H
#define SONOVOX_RENDER_SHARED_H

#include "sonovox_shared.h"  // DispatchBase, kSpecLocalSizeX

#include "shared_begin.h"

// --- render: the 3D view (engine/render, shaders/render_*.vert/.frag) ----------------------------
// Vertices are pulled from a storage buffer (gl_VertexIndex of an indexed draw), so any buffer with
// STORAGE usage holding this layout draws directly: the rig's posed vertex buffer included.
SVX_CONST(uint, kRenderBindingFrame, 0u);     // uniform RenderFrameUbo
SVX_CONST(uint, kRenderBindingVertices, 1u);  // storage RenderVertexGpu[]
SVX_CONST(uint, kRenderBindingTexture, 2u);   // combined image sampler (fan / label image, panels)

struct RenderVertexGpu {
  vec4 position_mm;  // xyz world mm, w = 1
  vec4 normal;       // xyz unit normal, w = 0
};

struct RenderFrameUbo {
  mat4 view_proj;    // world mm -> Vulkan clip space (y down, depth 0..1)
  vec4 eye_mm;       // camera position, w unused
  vec4 light_dir;    // unit vector toward the key light (world), w = ambient
  vec4 fill_dir;     // unit vector toward the fill light, w = its strength
};

struct RenderDrawPush {
  mat4 model;        // object -> world (normals use its upper 3x3: rigid transforms only)
  vec4 color;        // linear RGB, alpha = opacity
  vec4 params;       // x specular strength, y shininess, z 1: textured plane, w alpha cutoff
};
// --- end render -----------------------------------------------------------------------------------

#include "shared_end.h"
#endif
