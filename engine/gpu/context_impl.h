#pragma once
// Private: what a Context holds. On the heap so the debug messenger's user-data pointer stays valid
// when the Context value moves.
#include <atomic>
#include <cstddef>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "sonovox/gpu/context.h"
#include "sonovox/gpu/device_ref.h"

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

// What a DeviceRef shares: the device, its queue and whether a timed-out submission may still run.
// The Context's Impl is one; it is destroyed (device last) when the Context and every DeviceRef are gone.
struct DeviceLife {
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  bool owns_device = false;
  // A submit_and_wait() or Fence::wait gave up waiting: the GPU may still run that work.
  std::atomic<bool> submit_pending{false};
  std::mutex queue_mutex;  // settle()'s wait against concurrent settles
  // Waits for the queue (the whole device when owned) if submit_pending; clears it once idle or lost.
  void settle();
  virtual ~DeviceLife() = default;
};

namespace device_registry {
// Context::create registers its Impl under its VkDevice; DeviceRef looks it up; ~Impl unregisters.
void add(VkDevice device, const std::shared_ptr<DeviceLife>& life);
std::shared_ptr<DeviceLife> find(VkDevice device);
void remove(VkDevice device, const DeviceLife* life);
}  // namespace device_registry

// "SECONDS" (> 0, at most 1e7) as milliseconds; nullopt for anything else (env SONOVOX_GPU_TIMEOUT).
std::optional<std::chrono::milliseconds> parse_timeout_seconds(const char* text);

struct Context::Impl : DeviceLife {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  uint32_t queue_family = 0;
  bool owns_instance = false;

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
  std::chrono::milliseconds submit_timeout{kDefaultSubmitTimeout};

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() override;
};

}  // namespace sonovox::gpu
