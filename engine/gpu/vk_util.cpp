#include "vk_util.h"

#include <bit>
#include <cstdint>
#include <string>

namespace sonovox::gpu {

const char* vk_result_name(VkResult result) {
  switch (result) {
#define SVX_CASE(x) \
  case x:           \
    return #x
    SVX_CASE(VK_SUCCESS);
    SVX_CASE(VK_NOT_READY);
    SVX_CASE(VK_TIMEOUT);
    SVX_CASE(VK_EVENT_SET);
    SVX_CASE(VK_EVENT_RESET);
    SVX_CASE(VK_INCOMPLETE);
    SVX_CASE(VK_ERROR_OUT_OF_HOST_MEMORY);
    SVX_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY);
    SVX_CASE(VK_ERROR_INITIALIZATION_FAILED);
    SVX_CASE(VK_ERROR_DEVICE_LOST);
    SVX_CASE(VK_ERROR_MEMORY_MAP_FAILED);
    SVX_CASE(VK_ERROR_LAYER_NOT_PRESENT);
    SVX_CASE(VK_ERROR_EXTENSION_NOT_PRESENT);
    SVX_CASE(VK_ERROR_FEATURE_NOT_PRESENT);
    SVX_CASE(VK_ERROR_INCOMPATIBLE_DRIVER);
    SVX_CASE(VK_ERROR_TOO_MANY_OBJECTS);
    SVX_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED);
    SVX_CASE(VK_ERROR_FRAGMENTED_POOL);
    SVX_CASE(VK_ERROR_UNKNOWN);
    SVX_CASE(VK_ERROR_OUT_OF_POOL_MEMORY);
    SVX_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE);
    SVX_CASE(VK_ERROR_FRAGMENTATION);
    SVX_CASE(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS);
    SVX_CASE(VK_ERROR_VALIDATION_FAILED_EXT);
#undef SVX_CASE
    default:
      return "VkResult(unknown)";
  }
}

ErrorCode vk_error_code(VkResult result) {
  switch (result) {
    case VK_ERROR_OUT_OF_HOST_MEMORY:
    case VK_ERROR_OUT_OF_DEVICE_MEMORY:
    case VK_ERROR_OUT_OF_POOL_MEMORY:
    case VK_ERROR_FRAGMENTED_POOL:
    case VK_ERROR_FRAGMENTATION:
    case VK_ERROR_TOO_MANY_OBJECTS:
      return ErrorCode::OutOfMemory;
    case VK_ERROR_DEVICE_LOST:
      return ErrorCode::DeviceLost;
    case VK_ERROR_LAYER_NOT_PRESENT:
    case VK_ERROR_INCOMPATIBLE_DRIVER:
      return ErrorCode::NotFound;
    case VK_ERROR_EXTENSION_NOT_PRESENT:
    case VK_ERROR_FEATURE_NOT_PRESENT:
    case VK_ERROR_FORMAT_NOT_SUPPORTED:
      return ErrorCode::Unsupported;
    default:
      return ErrorCode::Internal;
  }
}

Error vk_fail(VkResult result, std::string_view what) {
  std::string text(what);
  text += " failed: ";
  text += vk_result_name(result);
  if (vk_result_name(result) == std::string_view("VkResult(unknown)")) {
    text += " (" + std::to_string(static_cast<int>(result)) + ")";
  }
  return Error{vk_error_code(result), std::move(text)};
}

uint32_t find_memory_type(const VkPhysicalDeviceMemoryProperties& props, uint32_t type_bits,
                          VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred) {
  uint32_t best = UINT32_MAX;
  int best_extra = 1 << 30;
  for (uint32_t i = 0; i < props.memoryTypeCount; ++i) {
    if ((type_bits & (1u << i)) == 0) continue;
    const VkMemoryPropertyFlags flags = props.memoryTypes[i].propertyFlags;
    if ((flags & required) != required) continue;
    const int extra = std::popcount(static_cast<uint32_t>(flags & ~(required | preferred))) +
                      2 * std::popcount(static_cast<uint32_t>(preferred & ~flags));
    if (extra < best_extra) {
      best = i;
      best_extra = extra;
    }
  }
  return best;
}

}  // namespace sonovox::gpu
