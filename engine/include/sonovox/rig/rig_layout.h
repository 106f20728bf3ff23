#pragma once
// C++ view of shaders/rig_shared.h with its std430 layout checks (the rules: sonovox/gpu/shared.h).
#include "sonovox/gpu/shared.h"
#include "rig_shared.h"

namespace sonovox::gpu::shader {

// --- rig: joints, weights, skinning ---
SVX_STD430(RigJointGpu, 304, 16, inverse_skinning, 64, dq_scale, 128, dq_real, 192, dq_dual, 208,
           head_radius, 224, axis, 240, fade, 256, children, 272, info, 288);
SVX_STD430(SkinRestVertexGpu, 24, 4, normal_oct, 12, weights, 20);
SVX_STD430(SkinVertexGpu, 32, 16, normal, 16);
SVX_STD430(RigSkinPush, 96, 16, method, 16, breath, 24, breath_params, 32);
static_assert(offsetof(RigSkinPush, dispatch) == 0);
// --- end rig ---
// --- rig: breathing ---
SVX_STD430(RigBreathGpu, 64, 16, heights, 16, amounts, 32, chest, 48);
static_assert(sizeof(RigBreathGpu) == sizeof(RigSkinPush::breath_params), "RigSkinPush carries one RigBreathGpu");
// rig: mapping
SVX_STD430(RigMapParams, 128, 16, counts, 16, counts_colliders, 32, accept, 48, breath, 64);
SVX_STD430(RigMapPush, 32, 4, point_count, 16);

}  // namespace sonovox::gpu::shader
