#version 460
// Marching cubes, pass 3, outputs through buffer device addresses (mc_emit.glsl; needs bufferDeviceAddress).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_buffer_reference_uvec2 : require
#define SVX_MC_EMIT_BDA
#include "mc_emit.glsl"
