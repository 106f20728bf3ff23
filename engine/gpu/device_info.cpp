// DeviceInfo: names, version strings and the JSON `sonovox info --gpu` prints.
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "sonovox/gpu/context.h"

namespace sonovox::gpu {
namespace {

std::string hex(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04x", v);
  return buf;
}

nlohmann::ordered_json features_json(const DeviceFeatures& f) {
  return {{"buffer_device_address", f.buffer_device_address},
          {"shader_int16", f.shader_int16},
          {"shader_int64", f.shader_int64},
          {"storage_buffer_16bit_access", f.storage_buffer_16bit_access},
          {"external_memory_host", f.external_memory_host}};
}

}  // namespace

std::string DeviceInfo::type_name() const {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
    default: return "other";
  }
}

std::string DeviceInfo::vendor_name() const {
  // PCI vendor ids, and Khronos-registered ids (VkVendorId) for vendors without one.
  switch (vendor_id) {
    case 0x10DE: return "NVIDIA";
    case 0x1002: return "AMD";
    case 0x8086: return "Intel";
    case 0x13B5: return "ARM";
    case 0x5143: return "Qualcomm";
    case 0x106B: return "Apple";
    case 0x1010: return "ImgTec";
    case VK_VENDOR_ID_MESA: return "Mesa";
    default: return "";
  }
}

std::string DeviceInfo::api_version_string() const {
  return std::to_string(VK_API_VERSION_MAJOR(api_version)) + "." +
         std::to_string(VK_API_VERSION_MINOR(api_version)) + "." +
         std::to_string(VK_API_VERSION_PATCH(api_version));
}

std::string DeviceInfo::driver_version_string() const {
  const uint32_t v = driver_version;
  if (vendor_id == 0x10DE) {  // NVIDIA: 10.8.8.6 bits
    return std::to_string((v >> 22) & 0x3ff) + "." + std::to_string((v >> 14) & 0xff) + "." +
           std::to_string((v >> 6) & 0xff) + "." + std::to_string(v & 0x3f);
  }
  // Mesa and most others use VK_MAKE_API_VERSION packing (Intel's 18.14 packing is Windows-only).
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
         std::to_string(VK_API_VERSION_PATCH(v));
}

std::string DeviceInfo::to_json() const {
  nlohmann::ordered_json j;
  j["index"] = index;
  j["name"] = name;
  j["type"] = type_name();
  j["vendor"] = vendor_name();
  j["vendor_id"] = hex(vendor_id);
  j["device_id"] = hex(device_id);
  j["driver_name"] = driver_name;
  j["driver_info"] = driver_info;
  j["driver_id"] = static_cast<int>(driver_id);
  j["api_version"] = api_version_string();
  j["driver_version"] = driver_version_string();
  j["driver_version_raw"] = driver_version;
  j["usable"] = usable;
  if (!usable) j["unusable_reason"] = unusable_reason;
  j["compute_queue_family"] = compute_queue_family == UINT32_MAX ? nlohmann::ordered_json(nullptr)
                                                                  : nlohmann::ordered_json(compute_queue_family);
  j["limits"] = {
      {"max_storage_buffer_range", limits.max_storage_buffer_range},
      {"max_compute_work_group_count", limits.max_compute_work_group_count},
      {"max_compute_work_group_size", limits.max_compute_work_group_size},
      {"max_compute_work_group_invocations", limits.max_compute_work_group_invocations},
      {"max_push_constants_size", limits.max_push_constants_size},
      {"max_per_stage_storage_buffers", limits.max_per_stage_storage_buffers},
      {"min_storage_buffer_offset_alignment", limits.min_storage_buffer_offset_alignment},
      {"max_memory_allocation_size", limits.max_memory_allocation_size},
      {"min_imported_host_pointer_alignment", limits.min_imported_host_pointer_alignment},
      {"timestamp_period_ns", limits.timestamp_period_ns},
      {"timestamp_valid_bits", limits.timestamp_valid_bits},
  };
  j["features_supported"] = features_json(supported);
  j["features_enabled"] = features_json(enabled);
  j["validation"] = validation;
  j["borrowed"] = borrowed;
  // Driver strings are not guaranteed UTF-8: replace bad bytes rather than throw.
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

}  // namespace sonovox::gpu
