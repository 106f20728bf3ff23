#pragma once
// C++ view of shaders/sonovox_shared.h (the one file GLSL and C++ both include), with the static layout
// check: every struct the shaders read is asserted to have its std430 size, member offsets and array
// stride here, so a member added on one side only, or a vec4 after a lone uint, fails the build.
//
// std430 rules used: uint/int/float align 4; uvec4/ivec4/vec4 align 16, size 16; mat4 = 4 vec4 columns
// (align 16, size 64); a struct aligns to its largest member; an array's stride is the element size
// rounded up to the element's alignment. glm's vec4 aligns to 4 in C++, so a vec4 must sit at a
// multiple of 16 explicitly (with padding uints) for the two layouts to agree.
#include <cstddef>
#include <type_traits>

#include "sonovox_shared.h"

namespace sonovox::gpu::shader {

// Member `m` of `S` at std430 offset `off`.
#define SVX_STD430_MEMBER(S, m, off) \
  static_assert(offsetof(S, m) == (off), #S "::" #m " is not at std430 offset " #off)
// `S` is `size` bytes and, aligned to `align`, packs into arrays without holes (std430 stride == size).
#define SVX_STD430_STRUCT(S, size, align)                                                 \
  static_assert(std::is_standard_layout_v<S> && std::is_trivially_copyable_v<S>,          \
                #S " must be a plain struct to be shared with GLSL");                     \
  static_assert(sizeof(S) == (size), #S " is not " #size " bytes as std430 lays it out"); \
  static_assert(sizeof(S) % (align) == 0, #S " size is not a multiple of its std430 alignment")

static_assert(sizeof(uint) == 4 && sizeof(uvec4) == 16 && sizeof(ivec4) == 16 && sizeof(vec4) == 16 &&
                  sizeof(mat4) == 64,
              "glm types do not have the std430 sizes the shared structs assume");

SVX_STD430_STRUCT(NanoSamplePush, 16, 4);
SVX_STD430_MEMBER(NanoSamplePush, dispatch, 0);
SVX_STD430_STRUCT(NanoSampleBdaPush, 32, 16);
SVX_STD430_MEMBER(NanoSampleBdaPush, dispatch, 0);
SVX_STD430_MEMBER(NanoSampleBdaPush, grid_address, 16);

SVX_STD430_STRUCT(DispatchBase, 16, 4);
SVX_STD430_MEMBER(DispatchBase, base, 0);
SVX_STD430_MEMBER(DispatchBase, count, 4);
SVX_STD430_MEMBER(DispatchBase, pad0, 8);
SVX_STD430_MEMBER(DispatchBase, pad1, 12);

SVX_STD430_STRUCT(TestFillPush, 32, 4);
SVX_STD430_MEMBER(TestFillPush, dispatch, 0);
SVX_STD430_MEMBER(TestFillPush, seed, 16);
SVX_STD430_MEMBER(TestFillPush, pad0, 20);
SVX_STD430_MEMBER(TestFillPush, pad1, 24);
SVX_STD430_MEMBER(TestFillPush, pad2, 28);

SVX_STD430_STRUCT(TestSaxpyPush, 32, 4);
SVX_STD430_MEMBER(TestSaxpyPush, dispatch, 0);
SVX_STD430_MEMBER(TestSaxpyPush, scale, 16);
SVX_STD430_MEMBER(TestSaxpyPush, bias, 20);
SVX_STD430_MEMBER(TestSaxpyPush, pad0, 24);
SVX_STD430_MEMBER(TestSaxpyPush, pad1, 28);

// --- mesh ---
SVX_STD430_STRUCT(McPush, 80, 16);
SVX_STD430_MEMBER(McPush, dispatch, 0);
SVX_STD430_MEMBER(McPush, first, 16);
SVX_STD430_MEMBER(McPush, total, 20);
SVX_STD430_MEMBER(McPush, vertex_offset, 24);
SVX_STD430_MEMBER(McPush, triangle_offset, 28);
SVX_STD430_MEMBER(McPush, origin_voxel, 32);
SVX_STD430_MEMBER(McPush, outputs, 48);
SVX_STD430_MEMBER(McPush, triangles, 64);
static_assert(offsetof(McPush, dispatch) == 0);
// --- end mesh ---

// dispatch_1d() writes a DispatchBase at the start of the push block (push_offset 0): kernels keep it first.
static_assert(offsetof(NanoSamplePush, dispatch) == 0 && offsetof(TestFillPush, dispatch) == 0 &&
              offsetof(TestSaxpyPush, dispatch) == 0);

// --- ultrasound: engine/ultrasound/us_layout.h ---

// --- render ---
SVX_STD430_STRUCT(RenderVertexGpu, 32, 16);
SVX_STD430_MEMBER(RenderVertexGpu, normal, 16);
SVX_STD430_STRUCT(RenderFrameUbo, 112, 16);
SVX_STD430_MEMBER(RenderFrameUbo, eye_mm, 64);
SVX_STD430_MEMBER(RenderFrameUbo, fill_dir, 96);
SVX_STD430_STRUCT(RenderDrawPush, 96, 16);
SVX_STD430_MEMBER(RenderDrawPush, color, 64);
SVX_STD430_MEMBER(RenderDrawPush, params, 80);
// The rig's posed skin (GpuSkinner::posed_vertices) draws as it is: same layout as RenderVertexGpu.
static_assert(sizeof(SkinVertexGpu) == sizeof(RenderVertexGpu) &&
                  offsetof(SkinVertexGpu, normal) == offsetof(RenderVertexGpu, normal),
              "SkinVertexGpu and RenderVertexGpu must share one layout");
// --- end render ---

// --- rig: joints, weights, skinning ---
SVX_STD430_STRUCT(RigJointGpu, 304, 16);
SVX_STD430_MEMBER(RigJointGpu, inverse_skinning, 64);
SVX_STD430_MEMBER(RigJointGpu, dq_scale, 128);
SVX_STD430_MEMBER(RigJointGpu, dq_real, 192);
SVX_STD430_MEMBER(RigJointGpu, dq_dual, 208);
SVX_STD430_MEMBER(RigJointGpu, head_radius, 224);
SVX_STD430_MEMBER(RigJointGpu, axis, 240);
SVX_STD430_MEMBER(RigJointGpu, fade, 256);
SVX_STD430_MEMBER(RigJointGpu, children, 272);
SVX_STD430_MEMBER(RigJointGpu, info, 288);
SVX_STD430_STRUCT(SkinRestVertexGpu, 24, 4);
SVX_STD430_MEMBER(SkinRestVertexGpu, normal_oct, 12);
SVX_STD430_MEMBER(SkinRestVertexGpu, weights, 20);
SVX_STD430_STRUCT(SkinVertexGpu, 32, 16);
SVX_STD430_MEMBER(SkinVertexGpu, normal, 16);
SVX_STD430_STRUCT(RigSkinPush, 96, 16);
SVX_STD430_MEMBER(RigSkinPush, method, 16);
SVX_STD430_MEMBER(RigSkinPush, breath, 24);
SVX_STD430_MEMBER(RigSkinPush, breath_params, 32);
static_assert(offsetof(RigSkinPush, dispatch) == 0);
// --- end rig ---
// --- rig: breathing ---
SVX_STD430_STRUCT(RigBreathGpu, 64, 16);
SVX_STD430_MEMBER(RigBreathGpu, heights, 16);
SVX_STD430_MEMBER(RigBreathGpu, amounts, 32);
SVX_STD430_MEMBER(RigBreathGpu, chest, 48);
static_assert(sizeof(RigBreathGpu) == sizeof(RigSkinPush::breath_params), "RigSkinPush carries one RigBreathGpu");
// rig: mapping
SVX_STD430_STRUCT(RigMapParams, 128, 16);
SVX_STD430_STRUCT(RigMapPush, 32, 4);
SVX_STD430_MEMBER(RigMapPush, point_count, 16);
SVX_STD430_MEMBER(RigMapParams, counts, 16);
SVX_STD430_MEMBER(RigMapParams, counts_colliders, 32);
SVX_STD430_MEMBER(RigMapParams, accept, 48);
SVX_STD430_MEMBER(RigMapParams, breath, 64);

}  // namespace sonovox::gpu::shader
