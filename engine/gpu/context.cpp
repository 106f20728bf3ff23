// Context: instance, device choice, device creation, or wrapping a host's handles.
#include "sonovox/gpu/context.h"

#include <cctype>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "context_impl.h"
#include "device_select.h"
#include "vk_util.h"

namespace sonovox::gpu {
namespace {

namespace sel = device_select_internal;
namespace val = validation_internal;

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::string(v) : std::string();
}

bool has_extension(const std::vector<VkExtensionProperties>& exts, const char* name) {
  for (const VkExtensionProperties& e : exts) {
    if (std::strcmp(e.extensionName, name) == 0) return true;
  }
  return false;
}

std::vector<VkExtensionProperties> instance_extensions() {
  uint32_t n = 0;
  std::vector<VkExtensionProperties> exts;
  if (vkEnumerateInstanceExtensionProperties(nullptr, &n, nullptr) != VK_SUCCESS) return exts;
  exts.resize(n);
  if (vkEnumerateInstanceExtensionProperties(nullptr, &n, exts.data()) != VK_SUCCESS) exts.clear();
  exts.resize(n);
  return exts;
}

// A headless instance: no surface or window-system extension, only debug utils when validating and
// portability enumeration where the loader offers it (so MoltenVK-style drivers are listed too).
Result<VkInstance> create_instance(const std::string& app_name, bool validation, ValidationLog* log) {
  uint32_t loader_version = VK_API_VERSION_1_0;
  if (vkEnumerateInstanceVersion(&loader_version) != VK_SUCCESS || loader_version < VK_API_VERSION_1_2) {
    return fail(ErrorCode::Unsupported, "the Vulkan loader supports Vulkan ", VK_API_VERSION_MAJOR(loader_version),
                ".", VK_API_VERSION_MINOR(loader_version), "; sonovox needs 1.2 (update libvulkan1)");
  }
  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  VkInstanceCreateFlags flags = 0;
  const std::vector<VkExtensionProperties> available = instance_extensions();
  if (has_extension(available, VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME)) {
    extensions.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
    flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;
  }
  VkDebugUtilsMessengerCreateInfoEXT messenger = val::messenger_info(log);
  if (validation) {
    // Enabled by name, so it does not depend on VK_INSTANCE_LAYERS being set.
    SVX_TRY(val::check_layer_available());
    layers.push_back(val::kLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }

  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = app_name.c_str();
  app.applicationVersion = VK_MAKE_API_VERSION(0, 0, 1, 0);
  app.pEngineName = "sonovox";
  app.engineVersion = VK_MAKE_API_VERSION(0, 0, 1, 0);
  app.apiVersion = VK_API_VERSION_1_2;

  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.pNext = validation ? &messenger : nullptr;  // also catches messages of vkCreate/DestroyInstance
  info.flags = flags;
  info.pApplicationInfo = &app;
  info.enabledLayerCount = static_cast<uint32_t>(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  VkInstance instance = VK_NULL_HANDLE;
  const VkResult r = vkCreateInstance(&info, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER) {
    Error e = vk_fail(r, "vkCreateInstance (Vulkan 1.2, headless)");
    e.code = ErrorCode::NotFound;
    e.message += "; no Vulkan 1.2 driver could be loaded (on a machine without a GPU install "
                 "mesa-vulkan-drivers for lavapipe; check VK_ICD_FILENAMES / VK_DRIVER_FILES)";
    return e;
  }
  SVX_VK_TRY(r, "vkCreateInstance (Vulkan 1.2, headless)");
  return instance;
}

Status create_messenger(Context::Impl& im) {
  auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
      vkGetInstanceProcAddr(im.instance, "vkCreateDebugUtilsMessengerEXT"));
  im.destroy_messenger = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
      vkGetInstanceProcAddr(im.instance, "vkDestroyDebugUtilsMessengerEXT"));
  if (create == nullptr || im.destroy_messenger == nullptr) {
    return fail(ErrorCode::Unsupported, "vkCreateDebugUtilsMessengerEXT is not available on this instance "
                "(VK_EXT_debug_utils not enabled)");
  }
  const VkDebugUtilsMessengerCreateInfoEXT info = val::messenger_info(&im.log);
  SVX_VK_TRY(create(im.instance, &info, nullptr, &im.messenger), "vkCreateDebugUtilsMessengerEXT");
  return ok_status();
}

std::vector<VkExtensionProperties> device_extensions(VkPhysicalDevice physical) {
  uint32_t n = 0;
  std::vector<VkExtensionProperties> exts;
  if (vkEnumerateDeviceExtensionProperties(physical, nullptr, &n, nullptr) != VK_SUCCESS) return exts;
  exts.resize(n);
  if (vkEnumerateDeviceExtensionProperties(physical, nullptr, &n, exts.data()) != VK_SUCCESS) exts.clear();
  exts.resize(n);
  return exts;
}

Status create_device(Context::Impl& im) {
  const DeviceFeatures& want = im.info.supported;  // everything optional the device has
  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  f12.bufferDeviceAddress = want.buffer_device_address ? VK_TRUE : VK_FALSE;
  VkPhysicalDeviceVulkan11Features f11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES};
  f11.pNext = &f12;
  f11.storageBuffer16BitAccess = want.storage_buffer_16bit_access ? VK_TRUE : VK_FALSE;
  VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  f2.pNext = &f11;
  f2.features.shaderInt16 = want.shader_int16 ? VK_TRUE : VK_FALSE;
  f2.features.shaderInt64 = want.shader_int64 ? VK_TRUE : VK_FALSE;

  // The spec requires enabling VK_KHR_portability_subset wherever a device offers it.
  std::vector<const char*> extensions;
  if (has_extension(device_extensions(im.physical), "VK_KHR_portability_subset")) {
    extensions.push_back("VK_KHR_portability_subset");
  }
  if (want.external_memory_host) extensions.push_back(VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME);

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queue.queueFamilyIndex = im.queue_family;
  queue.queueCount = 1;
  queue.pQueuePriorities = &priority;

  VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  info.pNext = &f2;
  info.queueCreateInfoCount = 1;
  info.pQueueCreateInfos = &queue;
  info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  SVX_VK_TRY(vkCreateDevice(im.physical, &info, nullptr, &im.device),
             "vkCreateDevice on '" + im.info.name + "'");
  im.owns_device = true;
  im.info.enabled = want;
  vkGetDeviceQueue(im.device, im.queue_family, 0, &im.queue);
  return ok_status();
}

Status create_owned(Context::Impl& im, const ContextDesc& desc) {
  Result<VkInstance> instance = create_instance(desc.app_name, desc.validation, &im.log);
  if (!instance) return instance.error();
  im.instance = *instance;
  im.owns_instance = true;
  if (desc.validation) {
    if (Status s = create_messenger(im); !s) return s;
  }

  Result<std::vector<VkPhysicalDevice>> physical = sel::enumerate_physical_devices(im.instance);
  if (!physical) return physical.error();
  std::vector<DeviceInfo> infos;
  for (uint32_t i = 0; i < physical->size(); ++i) infos.push_back(sel::query_device_info((*physical)[i], i));

  std::string filter = desc.device_filter;
  std::string origin = "ContextDesc::device_filter";
  if (filter.empty()) {
    filter = env("SONOVOX_GPU");
    origin = "SONOVOX_GPU";
  }
  Result<size_t> chosen = sel::choose_device(infos, filter, origin);
  if (!chosen) return chosen.error();
  im.physical = (*physical)[*chosen];
  im.info = infos[*chosen];
  im.queue_family = im.info.compute_queue_family;
  return create_device(im);
}

Status wrap_borrowed(Context::Impl& im, const ContextDesc& desc) {
  const BorrowedDevice& b = *desc.borrowed;
  if (b.instance == VK_NULL_HANDLE || b.physical == VK_NULL_HANDLE || b.device == VK_NULL_HANDLE ||
      b.queue == VK_NULL_HANDLE) {
    return fail(ErrorCode::InvalidArgument, "BorrowedDevice needs instance, physical, device and queue; got ",
                b.instance ? "" : "no instance ", b.physical ? "" : "no physical device ",
                b.device ? "" : "no device ", b.queue ? "" : "no queue");
  }
  im.instance = b.instance;
  im.physical = b.physical;
  im.device = b.device;
  im.queue = b.queue;
  im.queue_family = b.queue_family;
  if (desc.validation) {
    if (!b.debug_utils) {
      return fail(ErrorCode::InvalidArgument, "validation was requested for a borrowed device, but "
                  "BorrowedDevice::debug_utils is false: the host must enable VK_LAYER_KHRONOS_validation and "
                  "VK_EXT_debug_utils on its instance so sonovox can collect the messages");
    }
    if (Status s = create_messenger(im); !s) return s;
  }
  im.info = sel::query_device_info(b.physical, 0);
  if (VK_API_VERSION_MINOR(im.info.api_version) < 2 && VK_API_VERSION_MAJOR(im.info.api_version) == 1) {
    return fail(ErrorCode::Unsupported, "borrowed device '", im.info.name, "' ", im.info.unusable_reason);
  }
  uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(b.physical, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(b.physical, &count, families.data());
  if (b.queue_family >= count || (families[b.queue_family].queueFlags & VK_QUEUE_COMPUTE_BIT) == 0) {
    return fail(ErrorCode::InvalidArgument, "borrowed queue family ", b.queue_family, " of '", im.info.name,
                "' does not exist or has no compute support (", count, " families)");
  }
  im.info.compute_queue_family = b.queue_family;
  im.info.limits.timestamp_valid_bits = families[b.queue_family].timestampValidBits;
  im.info.enabled = b.enabled;
  im.info.borrowed = true;
  return ok_status();
}

Status create_submit_objects(Context::Impl& im) {
  VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT | VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
  pool.queueFamilyIndex = im.queue_family;
  SVX_VK_TRY(vkCreateCommandPool(im.device, &pool, nullptr, &im.submit_pool), "vkCreateCommandPool (submit)");
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = im.submit_pool;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  SVX_VK_TRY(vkAllocateCommandBuffers(im.device, &alloc, &im.submit_cmd), "vkAllocateCommandBuffers (submit)");
  VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  SVX_VK_TRY(vkCreateFence(im.device, &fence, nullptr, &im.submit_fence), "vkCreateFence (submit)");
  return ok_status();
}

}  // namespace

bool validation_requested_by_env() {
  std::string v = env("SONOVOX_VALIDATION");
  for (char& c : v) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return v == "1" || v == "on" || v == "true" || v == "yes";
}

Context::Impl::~Impl() {
  // Unregistered before the device goes, so a new device that reuses the handle value is never confused
  // with this one.
  device_registry::remove(device, this);
  if (device != VK_NULL_HANDLE) {
    // Nothing of ours may be pending when the pool goes: wait for the device we own; for a borrowed
    // one, only when a submission of ours timed out (the host's queue is otherwise none of our business).
    if (owns_device) {
      vkDeviceWaitIdle(device);
    } else if (queue != VK_NULL_HANDLE && submit_pending) {
      vkQueueWaitIdle(queue);
    }
    if (submit_fence != VK_NULL_HANDLE) vkDestroyFence(device, submit_fence, nullptr);
    if (submit_pool != VK_NULL_HANDLE) vkDestroyCommandPool(device, submit_pool, nullptr);
    if (owns_device) vkDestroyDevice(device, nullptr);
  }
  if (messenger != VK_NULL_HANDLE && destroy_messenger != nullptr) destroy_messenger(instance, messenger, nullptr);
  if (owns_instance && instance != VK_NULL_HANDLE) vkDestroyInstance(instance, nullptr);
}

Result<Context> Context::create(const ContextDesc& desc) {
  auto im = std::make_shared<Impl>();
  im->submit_timeout = desc.submit_timeout;
  if (const char* t = std::getenv("SONOVOX_GPU_TIMEOUT"); t != nullptr && *t != '\0' && !parse_timeout_seconds(t)) {
    return fail(ErrorCode::InvalidArgument, "env SONOVOX_GPU_TIMEOUT='", t,
                "': expected the submit timeout in seconds, a number > 0 (e.g. 1800)");
  }
  if (desc.submit_timeout.count() <= 0) {
    return fail(ErrorCode::InvalidArgument, "ContextDesc::submit_timeout must be positive, got ",
                desc.submit_timeout.count(), " ms");
  }
  Status made = desc.borrowed ? wrap_borrowed(*im, desc) : create_owned(*im, desc);
  if (!made) {  // ~Impl releases whatever was made
    Error e = made.error();
    for (const std::string& m : im->log.loader_messages()) e.message += "\n  loader: " + m;
    return e;
  }
  im->info.validation = desc.validation;
  if (im->messenger != VK_NULL_HANDLE) {
    im->set_object_name = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(
        vkGetInstanceProcAddr(im->instance, "vkSetDebugUtilsObjectNameEXT"));
  }
  vkGetPhysicalDeviceMemoryProperties(im->physical, &im->memory);
  SVX_TRY(create_submit_objects(*im));
  device_registry::add(im->device, im);
  return Context(std::move(im));
}

Result<std::vector<DeviceInfo>> Context::list_devices() {
  Result<VkInstance> instance = create_instance("sonovox list_devices", false, nullptr);
  if (!instance) return instance.error();
  Result<std::vector<VkPhysicalDevice>> physical = device_select_internal::enumerate_physical_devices(*instance);
  std::vector<DeviceInfo> infos;
  if (physical) {
    for (uint32_t i = 0; i < physical->size(); ++i) {
      infos.push_back(device_select_internal::query_device_info((*physical)[i], i));
    }
  }
  vkDestroyInstance(*instance, nullptr);
  if (!physical) return physical.error();
  return infos;
}

Context::Context(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
Context::Context(Context&&) noexcept = default;
Context& Context::operator=(Context&&) noexcept = default;
Context::~Context() = default;

const Context::Impl& Context::impl() const {
  SVX_CHECK(impl_ != nullptr, "use of a moved-from gpu::Context");
  return *impl_;
}

VkInstance Context::instance() const { return impl().instance; }
VkPhysicalDevice Context::physical_device() const { return impl().physical; }
VkDevice Context::device() const { return impl().device; }
VkQueue Context::queue() const { return impl().queue; }
uint32_t Context::queue_family() const { return impl().queue_family; }
const DeviceInfo& Context::info() const { return impl().info; }
const VkPhysicalDeviceMemoryProperties& Context::memory_properties() const { return impl().memory; }
bool Context::borrowed() const { return !impl().owns_device; }
bool Context::validation_enabled() const { return impl().messenger != VK_NULL_HANDLE; }

Status Context::wait_idle() const {
  SVX_VK_TRY(vkQueueWaitIdle(impl().queue), "vkQueueWaitIdle");
  return ok_status();
}

}  // namespace sonovox::gpu
