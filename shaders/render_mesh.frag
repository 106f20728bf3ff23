#version 450
// Lit surfaces (Lambert key + fill light, Blinn-Phong specular, ambient) or, with params.z = 1, a textured
// plane (the ultrasound fan) whose texels below the alpha cutoff are discarded.
#extension GL_GOOGLE_include_directive : require
#include "render_shared.h"

layout(set = 0, binding = kRenderBindingFrame, std140) uniform Frame { RenderFrameUbo frame; };
layout(set = 0, binding = kRenderBindingTexture) uniform sampler2D tex;
layout(push_constant, std430) uniform Push { RenderDrawPush pc; };

layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec2 v_uv;
layout(location = 0) out vec4 out_color;

void main() {
  if (pc.params.z > 0.5) {
    vec4 t = texture(tex, v_uv);
    if (t.a < pc.params.w) discard;
    out_color = vec4(t.rgb, pc.color.a);
    return;
  }
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;  // two-sided where culling is off
  vec3 to_eye = normalize(frame.eye_mm.xyz - v_world);
  vec3 key = frame.light_dir.xyz;
  float ambient = frame.light_dir.w;
  float diffuse = max(dot(n, key), 0.0) + frame.fill_dir.w * max(dot(n, frame.fill_dir.xyz), 0.0);
  float spec = pc.params.x * pow(max(dot(n, normalize(key + to_eye)), 0.0), pc.params.y);
  vec3 rgb = pc.color.rgb * (ambient + (1.0 - ambient) * diffuse) + vec3(spec);
  out_color = vec4(min(rgb, vec3(1.0)), pc.color.a);
}
