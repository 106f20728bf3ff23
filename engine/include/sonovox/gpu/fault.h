#pragma once
// The engine's two fault-prone Vulkan calls, with fault injection for tests (docs/RELIABILITY.md).
// SONOVOX_GPU_FAULT, read once per process:
//   alloc:N   the N-th device-memory allocation fails with VK_ERROR_OUT_OF_DEVICE_MEMORY (the rest succeed)
//   alloc-named:TEXT  the first allocation whose debug name contains TEXT fails so
//   submit:N  the N-th queue submission and every later one fail with VK_ERROR_DEVICE_LOST (a lost device
//             stays lost)
// Unset: the plain Vulkan calls. Every allocation and submission of the engine and its hosts goes through
// these, so tests can check that out-of-memory and device loss come back as errors, never as a crash.
#include <vulkan/vulkan.h>

namespace sonovox::gpu {

// `name`: what the memory is for (the buffer's or image's debug name; may be null).
VkResult allocate_memory(VkDevice device, const VkMemoryAllocateInfo* info, VkDeviceMemory* memory,
                         const char* name = nullptr);
VkResult queue_submit(VkQueue queue, uint32_t count, const VkSubmitInfo* submits, VkFence fence);

}  // namespace sonovox::gpu
