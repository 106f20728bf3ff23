#include "device_select.h"

#include <algorithm>
#include <cctype>
#include <string>

#include "vk_util.h"

namespace sonovox::gpu::device_select_internal {
namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

uint32_t pick_compute_queue_family(VkPhysicalDevice physical, uint32_t* valid_bits) {
  uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, families.data());
  // Prefer a universal (graphics + compute) family: the renderer shares it later, and it is the one
  // family every driver tests best. Among equals, one with timestamps.
  uint32_t best = UINT32_MAX;
  int best_score = -1;
  for (uint32_t i = 0; i < count; ++i) {
    const VkQueueFamilyProperties& f = families[i];
    if ((f.queueFlags & VK_QUEUE_COMPUTE_BIT) == 0 || f.queueCount == 0) continue;
    const int score = ((f.queueFlags & VK_QUEUE_GRAPHICS_BIT) ? 2 : 0) + (f.timestampValidBits > 0 ? 1 : 0);
    if (score > best_score) {
      best = i;
      best_score = score;
      *valid_bits = f.timestampValidBits;
    }
  }
  return best;
}

bool has_device_extension(VkPhysicalDevice physical, const char* name) {
  uint32_t n = 0;
  if (vkEnumerateDeviceExtensionProperties(physical, nullptr, &n, nullptr) != VK_SUCCESS) return false;
  std::vector<VkExtensionProperties> exts(n);
  if (vkEnumerateDeviceExtensionProperties(physical, nullptr, &n, exts.data()) != VK_SUCCESS) return false;
  for (const VkExtensionProperties& e : exts) {
    if (std::string_view(e.extensionName) == name) return true;
  }
  return false;
}

}  // namespace

DeviceInfo query_device_info(VkPhysicalDevice physical, uint32_t index) {
  DeviceInfo info;
  info.index = index;

  VkPhysicalDeviceProperties base{};
  vkGetPhysicalDeviceProperties(physical, &base);
  info.name = base.deviceName;
  info.type = base.deviceType;
  info.api_version = base.apiVersion;
  info.driver_version = base.driverVersion;
  info.vendor_id = base.vendorID;
  info.device_id = base.deviceID;

  const VkPhysicalDeviceLimits& l = base.limits;
  DeviceLimits& limits = info.limits;
  limits.max_storage_buffer_range = l.maxStorageBufferRange;
  for (int i = 0; i < 3; ++i) {
    limits.max_compute_work_group_count[i] = l.maxComputeWorkGroupCount[i];
    limits.max_compute_work_group_size[i] = l.maxComputeWorkGroupSize[i];
  }
  limits.max_compute_work_group_invocations = l.maxComputeWorkGroupInvocations;
  limits.max_push_constants_size = l.maxPushConstantsSize;
  limits.max_per_stage_storage_buffers = l.maxPerStageDescriptorStorageBuffers;
  limits.min_storage_buffer_offset_alignment = l.minStorageBufferOffsetAlignment;
  limits.timestamp_period_ns = l.timestampPeriod;

  info.compute_queue_family = pick_compute_queue_family(physical, &limits.timestamp_valid_bits);

  if (VK_API_VERSION_MAJOR(base.apiVersion) == 1 && VK_API_VERSION_MINOR(base.apiVersion) < 2) {
    info.usable = false;
    info.unusable_reason = "supports Vulkan " + info.api_version_string() + ", sonovox needs 1.2";
    return info;
  }
  if (info.compute_queue_family == UINT32_MAX) {
    info.usable = false;
    info.unusable_reason = "has no compute queue";
    return info;
  }
  info.usable = true;

  // Vulkan 1.2 core: driver properties and maintenance3 through vkGetPhysicalDeviceProperties2 (and the
  // host-pointer import's alignment where VK_EXT_external_memory_host is offered).
  info.supported.external_memory_host = has_device_extension(physical, VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME);
  VkPhysicalDeviceExternalMemoryHostPropertiesEXT host{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTERNAL_MEMORY_HOST_PROPERTIES_EXT};
  VkPhysicalDeviceMaintenance3Properties maint3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
  maint3.pNext = info.supported.external_memory_host ? &host : nullptr;
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  driver.pNext = &maint3;
  VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props2.pNext = &driver;
  vkGetPhysicalDeviceProperties2(physical, &props2);
  info.driver_name = driver.driverName;
  info.driver_info = driver.driverInfo;
  info.driver_id = driver.driverID;
  limits.max_memory_allocation_size = maint3.maxMemoryAllocationSize;
  if (info.supported.external_memory_host) limits.min_imported_host_pointer_alignment = host.minImportedHostPointerAlignment;

  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  VkPhysicalDeviceVulkan11Features f11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES};
  f11.pNext = &f12;
  VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  f2.pNext = &f11;
  vkGetPhysicalDeviceFeatures2(physical, &f2);
  info.supported.buffer_device_address = f12.bufferDeviceAddress == VK_TRUE;
  info.supported.shader_int16 = f2.features.shaderInt16 == VK_TRUE;
  info.supported.shader_int64 = f2.features.shaderInt64 == VK_TRUE;
  info.supported.storage_buffer_16bit_access = f11.storageBuffer16BitAccess == VK_TRUE;
  return info;
}

Result<std::vector<VkPhysicalDevice>> enumerate_physical_devices(VkInstance instance) {
  // The loader skips drivers that fail to initialise (here: intel/radeon ICDs without their hardware);
  // it returns VK_ERROR_INITIALIZATION_FAILED only when none works. VK_INCOMPLETE means "ask again".
  for (int attempt = 0; attempt < 4; ++attempt) {
    uint32_t count = 0;
    VkResult r = vkEnumeratePhysicalDevices(instance, &count, nullptr);
    if (r != VK_SUCCESS && r != VK_INCOMPLETE) {
      Error e = vk_fail(r, "vkEnumeratePhysicalDevices");
      e.code = ErrorCode::NotFound;
      e.message += "; no Vulkan driver could be initialised (on a machine without a GPU install "
                   "mesa-vulkan-drivers for lavapipe, or point VK_ICD_FILENAMES at a working ICD json)";
      return e;
    }
    std::vector<VkPhysicalDevice> devices(count);
    r = vkEnumeratePhysicalDevices(instance, &count, devices.data());
    if (r == VK_INCOMPLETE) continue;
    if (r != VK_SUCCESS) return vk_fail(r, "vkEnumeratePhysicalDevices");
    devices.resize(count);
    if (devices.empty()) {
      return fail(ErrorCode::NotFound,
                  "the Vulkan loader reports no physical device (install mesa-vulkan-drivers for the "
                  "lavapipe CPU driver, or check VK_ICD_FILENAMES / VK_DRIVER_FILES)");
    }
    return devices;
  }
  return fail(ErrorCode::Internal, "vkEnumeratePhysicalDevices kept returning VK_INCOMPLETE");
}

int type_rank(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
  }
}

bool name_matches(std::string_view name, std::string_view filter) {
  return lower(name).find(lower(filter)) != std::string::npos;
}

std::string describe_devices(const std::vector<DeviceInfo>& devices) {
  std::string out;
  for (const DeviceInfo& d : devices) {
    out += "  [" + std::to_string(d.index) + "] " + d.name + " (" + d.type_name() + ", Vulkan " +
           d.api_version_string();
    if (!d.driver_name.empty()) out += ", " + d.driver_name;
    if (!d.usable) out += ", unusable: " + d.unusable_reason;
    out += ")\n";
  }
  if (out.empty()) out = "  (none)\n";
  return out;
}

Result<size_t> choose_device(const std::vector<DeviceInfo>& devices, std::string_view filter,
                             std::string_view filter_origin) {
  if (!filter.empty()) {
    const DeviceInfo* unusable_match = nullptr;
    for (size_t i = 0; i < devices.size(); ++i) {
      if (!name_matches(devices[i].name, filter)) continue;
      if (devices[i].usable) return i;
      if (unusable_match == nullptr) unusable_match = &devices[i];
    }
    if (unusable_match != nullptr) {
      return fail(ErrorCode::Unsupported, filter_origin, "='", filter, "' selects '", unusable_match->name,
                  "', which ", unusable_match->unusable_reason, "; available devices:\n",
                  describe_devices(devices));
    }
    return fail(ErrorCode::NotFound, filter_origin, "='", filter,
                "' matches no Vulkan device name (case-insensitive substring); available devices:\n",
                describe_devices(devices));
  }
  size_t best = devices.size();
  for (size_t i = 0; i < devices.size(); ++i) {
    if (!devices[i].usable) continue;
    if (best == devices.size() || type_rank(devices[i].type) < type_rank(devices[best].type)) best = i;
  }
  if (best == devices.size()) {
    return fail(ErrorCode::Unsupported, "no Vulkan device supports Vulkan 1.2 with a compute queue; devices:\n",
                describe_devices(devices));
  }
  return best;
}

}  // namespace sonovox::gpu::device_select_internal
