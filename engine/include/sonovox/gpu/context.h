#pragma once
// Context: a headless Vulkan 1.2 instance + device + one compute queue, created by sonovox or borrowed
// from a host engine. Every other engine/gpu object is made from a Context and holds a share in it
// (gpu::DeviceRef, device_ref.h): an owned device is destroyed only after the Context and the last object
// made on it are gone, whatever order a host destroys them in. On a borrowed device the host must destroy
// sonovox's objects before its own device (as the C ABI does).
//
//   auto ctx = sonovox::gpu::Context::create({.validation = true});
//   if (!ctx) { report(ctx.error().message); }
//
// Device choice: discrete > integrated > virtual > CPU (lavapipe), first in enumeration order within a
// type; `ContextDesc::device_filter` or else env SONOVOX_GPU (case-insensitive substring of the device
// name) forces one. Vulkan entry points are the system loader's (libvulkan.so.1); borrowed handles must
// come from that same loader.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <vulkan/vulkan.h>

#include "sonovox/result.h"

namespace sonovox::gpu {

// True when env SONOVOX_VALIDATION is "1" (or "on"/"true"/"yes"): the default of ContextDesc::validation.
bool validation_requested_by_env();

// The default of ContextDesc::submit_timeout: 10 minutes, or env SONOVOX_GPU_TIMEOUT (seconds, > 0; e.g.
// "1800" for a heavy job on a loaded CPU driver, "0.5" to force a timeout in tests). An unparsable value
// is ignored with the default kept.
inline constexpr std::chrono::milliseconds kDefaultSubmitTimeout{600'000};
std::chrono::milliseconds submit_timeout_from_env();

// Optional device features sonovox turns on when the device has them.
struct DeviceFeatures {
  bool buffer_device_address = false;        // VkPhysicalDeviceVulkan12Features::bufferDeviceAddress
  bool shader_int16 = false;                 // VkPhysicalDeviceFeatures::shaderInt16
  bool shader_int64 = false;                 // VkPhysicalDeviceFeatures::shaderInt64
  bool storage_buffer_16bit_access = false;  // VkPhysicalDeviceVulkan11Features::storageBuffer16BitAccess
  bool external_memory_host = false;         // VK_EXT_external_memory_host (Buffer::import_host)
};

// Handles a host engine already created (Unity's IUnityGraphicsVulkan hands these over). The Context
// uses them and never destroys them; the host destroys them after the Context is gone. The host must
// not use `queue` from another thread while sonovox submits to it.
struct BorrowedDevice {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  uint32_t queue_family = 0;  // must support compute
  VkQueue queue = VK_NULL_HANDLE;
  DeviceFeatures enabled;     // what the host enabled on `device` (Vulkan cannot tell us)
  // The host enabled VK_EXT_debug_utils (and the validation layer) on `instance`: with
  // ContextDesc::validation the Context then adds its own messenger to count messages.
  bool debug_utils = false;
};

struct ContextDesc {
  // Enable VK_LAYER_KHRONOS_validation and count its warnings and errors. create() fails when it is
  // requested but not installed.
  bool validation = validation_requested_by_env();
  std::string app_name = "sonovox";
  // Case-insensitive substring of the device name; empty: env SONOVOX_GPU; both empty: best by type.
  std::string device_filter;
  // Wrap a host's device instead of creating one (then device_filter is ignored).
  std::optional<BorrowedDevice> borrowed;
  // How long submit_and_wait() waits for the GPU before it reports a timeout (an error naming the setting;
  // the timed-out work is waited for before anything it uses is freed, see DeviceRef::settle).
  std::chrono::milliseconds submit_timeout = submit_timeout_from_env();
};

struct DeviceLimits {
  uint64_t max_storage_buffer_range = 0;       // bytes one storage-buffer binding may span
  uint32_t max_compute_work_group_count[3] = {};
  uint32_t max_compute_work_group_size[3] = {};
  uint32_t max_compute_work_group_invocations = 0;
  uint32_t max_push_constants_size = 0;
  uint32_t max_per_stage_storage_buffers = 0;  // maxPerStageDescriptorStorageBuffers (0: not read)
  uint64_t min_storage_buffer_offset_alignment = 0;
  uint64_t max_memory_allocation_size = 0;     // VkPhysicalDeviceMaintenance3Properties
  uint64_t min_imported_host_pointer_alignment = 0;  // VK_EXT_external_memory_host (0: not supported)
  float timestamp_period_ns = 0.0f;            // nanoseconds per timestamp tick
  uint32_t timestamp_valid_bits = 0;           // of the compute queue family; 0: no timestamps
};

// What `sonovox info --gpu` prints.
struct DeviceInfo {
  uint32_t index = 0;  // position in vkEnumeratePhysicalDevices order
  std::string name;
  VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
  std::string driver_name;   // VkPhysicalDeviceDriverProperties
  std::string driver_info;
  VkDriverId driver_id = static_cast<VkDriverId>(0);
  uint32_t api_version = 0;     // VK_MAKE_API_VERSION packed
  uint32_t driver_version = 0;  // vendor-specific packing, see driver_version_string()
  uint32_t vendor_id = 0;
  uint32_t device_id = 0;
  DeviceLimits limits;
  uint32_t compute_queue_family = UINT32_MAX;  // UINT32_MAX: none
  bool usable = false;         // Vulkan >= 1.2 and a compute queue
  std::string unusable_reason;
  DeviceFeatures supported;
  DeviceFeatures enabled;      // only meaningful for Context::info()
  bool validation = false;     // Context::info(): validation layer on
  bool borrowed = false;       // Context::info(): handles belong to a host

  std::string type_name() const;              // "discrete", "integrated", "virtual", "cpu", "other"
  std::string vendor_name() const;            // "NVIDIA", "AMD", "Intel", "Mesa", ... or ""
  std::string api_version_string() const;     // "1.3.279"
  std::string driver_version_string() const;  // decoded the way the vendor packs it
  std::string to_json() const;                // one JSON object, keys as the fields above
};

class Context {
 public:
  static Result<Context> create(const ContextDesc& desc = {});
  // Every physical device the loader reports (drivers that fail to load are skipped by the loader).
  static Result<std::vector<DeviceInfo>> list_devices();

  Context(Context&&) noexcept;
  Context& operator=(Context&&) noexcept;
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  ~Context();  // drops its share; the last share waits for the device to go idle, then destroys what it owns

  VkInstance instance() const;
  VkPhysicalDevice physical_device() const;
  VkDevice device() const;
  VkQueue queue() const;
  uint32_t queue_family() const;
  const DeviceInfo& info() const;
  const DeviceLimits& limits() const { return info().limits; }
  const DeviceFeatures& features() const { return info().enabled; }
  const VkPhysicalDeviceMemoryProperties& memory_properties() const;
  bool borrowed() const;
  bool validation_enabled() const;

  // Validation-layer messages of severity WARNING or ERROR seen so far (text kept for the first 256).
  size_t validation_message_count() const;
  std::vector<std::string> validation_messages() const;
  // The Vulkan loader's warnings/errors ("Loader Message", e.g. a driver json whose library does not
  // load). They describe the machine, not our API use, so they are not in the count above.
  std::vector<std::string> loader_messages() const;
  std::string validation_report() const;  // all of the above joined by newlines, for test failure output
  void clear_validation_messages();       // clears the count and the validation texts

  // Gives `handle` a name in validation messages and debuggers (a no-op without VK_EXT_debug_utils).
  void set_debug_name(VkObjectType type, uint64_t handle, const char* name) const;

  // Records a primary command buffer with `record(cmd)`, submits it to the queue and waits for it.
  // `record` returns void or Status; a failed Status is returned without submitting. A global
  // memory barrier (all writes -> host reads and later commands) closes the buffer, so the host and the
  // next submission see everything it wrote. Not thread-safe: one submitter at a time.
  template <class Record>
  Status submit_and_wait(Record&& record) {
    if constexpr (std::is_void_v<std::invoke_result_t<Record&, VkCommandBuffer>>) {
      return submit_and_wait_impl([&record](VkCommandBuffer cmd) -> Status {
        record(cmd);
        return ok_status();
      });
    } else {
      return submit_and_wait_impl(std::function<Status(VkCommandBuffer)>(std::ref(record)));
    }
  }

  Status wait_idle() const;  // vkQueueWaitIdle on our queue

  struct Impl;  // engine/gpu/context_impl.h

 private:
  explicit Context(std::shared_ptr<Impl> impl);
  Status submit_and_wait_impl(const std::function<Status(VkCommandBuffer)>& record);
  const Impl& impl() const;
  std::shared_ptr<Impl> impl_;  // shared with every DeviceRef; on the heap: the messenger points into it
};

}  // namespace sonovox::gpu
