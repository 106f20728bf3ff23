#version 450
// The 3D view's meshes: vertices pulled from a storage buffer (RenderVertexGpu) by gl_VertexIndex of an
// indexed draw, transformed by the draw's model matrix and the frame's view-projection.
#extension GL_GOOGLE_include_directive : require
#include "render_shared.h"

layout(set = 0, binding = kRenderBindingFrame, std140) uniform Frame { RenderFrameUbo frame; };
layout(set = 0, binding = kRenderBindingVertices, std430) readonly buffer Vertices { RenderVertexGpu verts[]; };
layout(push_constant, std430) uniform Push { RenderDrawPush pc; };

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec2 v_uv;

void main() {
  RenderVertexGpu v = verts[gl_VertexIndex];
  vec4 world = pc.model * vec4(v.position_mm.xyz, 1.0);
  v_world = world.xyz;
  v_normal = mat3(pc.model) * v.normal.xyz;
  v_uv = v.normal.xy;  // textured planes keep their texture coordinates here
  gl_Position = frame.view_proj * world;
}
