// Shared between GLSL (shaders/*.comp include it) and C++ (engine/include/sonovox/gpu/shared.h includes
// it): the engine/gpu conventions, the NanoVDB sampling and test kernels' structs. Each stage keeps its own
// beside it (mesh_shared.h, rig_shared.h, us_shared.h, render_shared.h, with the C++ layout checks in the
// stage: engine/mesh/mesh_layout.h, sonovox/rig/rig_layout.h, engine/ultrasound/us_layout.h,
// engine/render/render_layout.h), so a change to one stage's structs rebuilds only that stage. Only 4-byte scalars and 16-byte vectors,
// so std430 and C++ layouts agree; the C++ side static_asserts the sizes and offsets.
#ifndef SONOVOX_SHARED_H
#define SONOVOX_SHARED_H

#include "shared_begin.h"

// --- engine/gpu conventions ---------------------------------------------------------------------
// Specialization constant id that carries a compute shader's local_size_x
// (`layout(local_size_x_id = kSpecLocalSizeX) in;`), so C++ picks the size at pipeline creation.
SVX_CONST(uint, kSpecLocalSizeX, 0u);

// dispatch_1d() (engine/gpu/dispatch.h) splits a 1-D launch into several vkCmdDispatch calls when the group
// count would exceed maxComputeWorkGroupCount[0]. Before each one it writes this struct into the push
// constants (at offset 0 unless told otherwise): the element index is `base + gl_GlobalInvocationID.x`,
// and invocations with index >= count return.
struct DispatchBase {
  uint base;   // index of the first element this vkCmdDispatch covers
  uint count;  // total number of elements of the whole launch
  uint pad0;
  uint pad1;
};

// --- NanoVDB label sampling (tests/gpu, ultrasound sampler later) --------------------------------
SVX_CONST(uint, kNanoSampleBindingGrid, 0u);     // NanoVDB buffer (uint words)
SVX_CONST(uint, kNanoSampleBindingPoints, 1u);   // ivec4 index coordinates
SVX_CONST(uint, kNanoSampleBindingOut, 2u);      // uint labels
SVX_CONST(uint, kNanoSampleLocalSize, 64u);


// nano_sample.comp: labels[i] = label(points[i]), i < dispatch.count.
struct NanoSamplePush {
  DispatchBase dispatch;
};

// nano_sample_bda.comp: the same through the grid's buffer device address (grids of any size).
SVX_CONST(uint, kNanoSampleBdaBindingPoints, 0u);  // ivec4 index coordinates
SVX_CONST(uint, kNanoSampleBdaBindingOut, 1u);     // uint labels
struct NanoSampleBdaPush {
  DispatchBase dispatch;
  uvec4 grid_address;  // .xy = the grid buffer's VkDeviceAddress (low, high); .zw unused
};

// --- tests/gpu: test_fill.comp (out[i] = f(i)) and test_saxpy.comp (out[i] = a[i] * scale + b[i] + bias) --
SVX_CONST(uint, kTestFillBindingOut, 0u);    // uint values
SVX_CONST(uint, kTestSaxpyBindingA, 0u);     // uint inputs
SVX_CONST(uint, kTestSaxpyBindingB, 1u);     // uint inputs
SVX_CONST(uint, kTestSaxpyBindingOut, 2u);   // uint outputs

struct TestFillPush {
  DispatchBase dispatch;
  uint seed;       // f(i) = (i * 2654435761u) ^ seed
  uint pad0;
  uint pad1;
  uint pad2;
};

struct TestSaxpyPush {
  DispatchBase dispatch;
  uint scale;
  uint bias;
  uint pad0;
  uint pad1;
};

#include "shared_end.h"
#endif
