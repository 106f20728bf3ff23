#version 450
// A full-viewport quad (two triangles from gl_VertexIndex 0..5) for the 2D image panels; params.xy scale
// and params.zw offset the quad in normalised device coordinates (aspect-preserving fit).
#extension GL_GOOGLE_include_directive : require
#include "render_shared.h"

layout(push_constant, std430) uniform Push { RenderDrawPush pc; };
layout(location = 0) out vec2 v_uv;

void main() {
  const vec2 corners[6] = vec2[](vec2(0, 0), vec2(1, 0), vec2(1, 1), vec2(0, 0), vec2(1, 1), vec2(0, 1));
  vec2 c = corners[gl_VertexIndex];
  v_uv = c;
  gl_Position = vec4((c * 2.0 - 1.0) * pc.params.xy + pc.params.zw, 0.0, 1.0);
}
