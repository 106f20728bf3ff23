#pragma once
// Private: what a Context holds. On the heap so the debug messenger's user-data pointer stays valid
// when the Context value moves.
#include <cstddef>
#include <mutex>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "sonovox/gpu/context.h"

namespace sonovox::gpu {

// Warnings and errors from VK_EXT_debug_utils, filled from whatever thread the layer calls back on.
// The loader's own reports (id name "Loader Message": a driver json whose library fails to load, ...)
// describe the machine, not sonovox's use of Vulkan: they are kept apart and not counted.
class ValidationLog {
 public:
  static constexpr size_t kMaxStored = 256;
  void add(std::string text);
  void add_loader(std::string text);
  size_t count() const;
  std::vector<std::string> messages() const;
  std::vector<std::string> loader_messages() const;
  void clear();

 private:
  mutable std::mutex mutex_;
  size_t count_ = 0;
  std::vector<std::string> messages_;
  std::vector<std::string> loader_;
};

namespace validation_internal {
// Extension / layer names.
inline constexpr const char* kLayer = "VK_LAYER_KHRONOS_validation";
// Severity WARNING|ERROR, every message type; the callback counts into the ValidationLog `log`.
VkDebugUtilsMessengerCreateInfoEXT messenger_info(ValidationLog* log);
// Ok when the validation layer and VK_EXT_debug_utils are available to vkCreateInstance.
Status check_layer_available();
}  // namespace validation_internal

struct Context::Impl {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t queue_family = 0;
  bool owns_instance = false;
  bool owns_device = false;

  ValidationLog log;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  PFN_vkDestroyDebugUtilsMessengerEXT destroy_messenger = nullptr;
  PFN_vkSetDebugUtilsObjectNameEXT set_object_name = nullptr;

  DeviceInfo info;
  VkPhysicalDeviceMemoryProperties memory{};

  // submit_and_wait(): one reusable command buffer and fence.
  VkCommandPool submit_pool = VK_NULL_HANDLE;
  VkCommandBuffer submit_cmd = VK_NULL_HANDLE;
  VkFence submit_fence = VK_NULL_HANDLE;
  std::chrono::milliseconds submit_timeout{120'000};
  bool submit_pending = false;  // a submit_and_wait() gave up waiting: the GPU may still run it

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl();
};

}  // namespace sonovox::gpu
