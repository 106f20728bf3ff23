#version 460
// Marching cubes, pass 3, outputs through storage-buffer bindings (mc_emit.glsl).
#extension GL_GOOGLE_include_directive : require
#include "mc_emit.glsl"
