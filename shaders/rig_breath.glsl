// The rest-space breathing field (engine/rig/deformation.cpp breath_offset(), the exact mirror in float):
// include after sonovox_shared.h. Fill SvxBreathGpu from RigBreathGpu (to_gpu() in sonovox/rig/deformation.h).
#ifndef SONOVOX_RIG_BREATH_GLSL
#define SONOVOX_RIG_BREATH_GLSL

#define SvxBreathGpu RigBreathGpu

const float kSvxBreathShiftInner = 0.25, kSvxBreathShiftOuter = 0.9;
const float kSvxBreathChestInner = 0.7, kSvxBreathChestOuter = 1.0;

float svx_breath_sstep(float e0, float e1, float x) {
  float t = clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Displacement (mm) of rest point q_mm at the field's phase.
vec3 svx_breath_offset(SvxBreathGpu b, vec3 q_mm) {
  if (!(b.amounts.z > 0.5)) return vec3(0.0);
  float u = (q_mm.x - b.trunk.x) / b.trunk.z;
  float v = (q_mm.y - b.trunk.y) / b.trunk.w;
  float rho = sqrt(u * u + v * v);
  float pelvis_z = b.heights.x, z_full = b.heights.y, diaphragm_z = b.heights.z, top_z = b.heights.w;
  float h = svx_breath_sstep(pelvis_z, z_full, q_mm.z) * (1.0 - svx_breath_sstep(diaphragm_z, top_z, q_mm.z));
  float w = 1.0 - svx_breath_sstep(kSvxBreathShiftInner, kSvxBreathShiftOuter, rho);
  float g = svx_breath_sstep(b.chest.x, diaphragm_z, q_mm.z) * (1.0 - svx_breath_sstep(b.chest.y, top_z, q_mm.z));
  float c = 1.0 - svx_breath_sstep(kSvxBreathChestInner, kSvxBreathChestOuter, rho);
  float phi = u * svx_breath_sstep(-0.5, 0.5, u);
  float e = b.amounts.y * g * c;
  return vec3(e * phi, e * v, -b.amounts.x * h * w);
}

#endif
