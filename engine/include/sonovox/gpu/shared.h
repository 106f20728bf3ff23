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
// Both at once: SVX_STD430(S, size, align, member, offset, member, offset, ...) (any number of pairs).
#define SVX_STD430(S, size, align, ...) \
  SVX_STD430_STRUCT(S, size, align) __VA_OPT__(; SVX_STD430_EXPAND(SVX_STD430_PAIRS(S, __VA_ARGS__)))
#define SVX_STD430_PAIRS(S, m, off, ...) \
  SVX_STD430_MEMBER(S, m, off) __VA_OPT__(; SVX_STD430_PAIRS_AGAIN SVX_STD430_PARENS(S, __VA_ARGS__))
#define SVX_STD430_PAIRS_AGAIN() SVX_STD430_PAIRS
#define SVX_STD430_PARENS ()
#define SVX_STD430_EXPAND(...) SVX_STD430_EXPAND3(SVX_STD430_EXPAND3(SVX_STD430_EXPAND3(__VA_ARGS__)))
#define SVX_STD430_EXPAND3(...) SVX_STD430_EXPAND2(SVX_STD430_EXPAND2(SVX_STD430_EXPAND2(__VA_ARGS__)))
#define SVX_STD430_EXPAND2(...) SVX_STD430_EXPAND1(SVX_STD430_EXPAND1(SVX_STD430_EXPAND1(__VA_ARGS__)))
#define SVX_STD430_EXPAND1(...) __VA_ARGS__

static_assert(sizeof(uint) == 4 && sizeof(uvec4) == 16 && sizeof(ivec4) == 16 && sizeof(vec4) == 16 &&
                  sizeof(mat4) == 64,
              "glm types do not have the std430 sizes the shared structs assume");

SVX_STD430(NanoSamplePush, 16, 4, dispatch, 0);
SVX_STD430(NanoSampleBdaPush, 32, 16, dispatch, 0, grid_address, 16);

SVX_STD430(DispatchBase, 16, 4, base, 0, count, 4, pad0, 8, pad1, 12);

SVX_STD430(TestFillPush, 32, 4, dispatch, 0, seed, 16, pad0, 20, pad1, 24, pad2, 28);

SVX_STD430(TestSaxpyPush, 32, 4, dispatch, 0, scale, 16, bias, 20, pad0, 24, pad1, 28);

// dispatch_1d() writes a DispatchBase at the start of the push block (push_offset 0): kernels keep it first.
static_assert(offsetof(NanoSamplePush, dispatch) == 0 && offsetof(TestFillPush, dispatch) == 0 &&
              offsetof(TestSaxpyPush, dispatch) == 0);

// Each stage checks its own structs: engine/mesh/mesh_layout.h, sonovox/rig/rig_layout.h,
// engine/ultrasound/us_layout.h, engine/render/render_layout.h.

}  // namespace sonovox::gpu::shader
