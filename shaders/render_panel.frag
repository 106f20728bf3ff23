#version 450
// A 2D image panel: the image over black (alpha = fan mask).
#extension GL_GOOGLE_include_directive : require
#include "render_shared.h"

layout(set = 0, binding = kRenderBindingTexture) uniform sampler2D tex;
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 out_color;

void main() {
  vec4 t = texture(tex, v_uv);
  out_color = vec4(t.rgb * t.a, 1.0);
}
