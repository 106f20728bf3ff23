#pragma once
// Private helpers of engine/gpu: VkResult -> Error, memory-type choice. Not installed, not for hosts.
#include <string_view>

#include <vulkan/vulkan.h>

#include "sonovox/gpu/ownership.h"
#include "sonovox/result.h"

namespace sonovox::gpu {

const char* vk_result_name(VkResult result);
ErrorCode vk_error_code(VkResult result);

// An Error naming the call that failed and the VkResult it returned, e.g.
// "vkAllocateMemory (storage buffer, 1024 bytes) failed: VK_ERROR_OUT_OF_DEVICE_MEMORY".
Error vk_fail(VkResult result, std::string_view what);

// Index of a memory type allowed by `type_bits` that has every `required` flag. Among those, the one with
// the fewest flags outside `required | preferred` wins (so DeviceLocal picks a pure device heap on a
// discrete GPU, not the small host-visible BAR window). UINT32_MAX when none fits.
uint32_t find_memory_type(const VkPhysicalDeviceMemoryProperties& props, uint32_t type_bits,
                          VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred);

}  // namespace sonovox::gpu

// Returns (as an Error) from the enclosing function when a Vulkan call fails.
#define SVX_VK_TRY(expr, what)                                        \
  do {                                                                \
    const VkResult svx_vk_result_ = (expr);                           \
    if (svx_vk_result_ != VK_SUCCESS) {                               \
      return ::sonovox::gpu::vk_fail(svx_vk_result_, (what));         \
    }                                                                 \
  } while (0)

namespace sonovox::gpu {

// vkCreateX(device, &info, nullptr, &handle) checked (`what` names it in the error), the handle wrapped as an
// Owned W (W::wrap(device, handle, Ownership::Owned)).
template <class W, class Handle, class Info, class Create>
Result<W> create_owned(VkDevice device, Create create, const Info& info, const char* what) {
  Handle handle = VK_NULL_HANDLE;
  SVX_VK_TRY(create(device, &info, nullptr, &handle), what);
  return W::wrap(device, handle, Ownership::Owned);
}

}  // namespace sonovox::gpu
