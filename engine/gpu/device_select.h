#pragma once
// Private: physical-device queries and the choice among them (tests reach these directly).
#include <string>
#include <string_view>
#include <vector>

#include <vulkan/vulkan.h>

#include "sonovox/gpu/context.h"
#include "sonovox/result.h"

namespace sonovox::gpu::device_select_internal {

// Properties, driver, limits, compute queue family and optional features of one physical device.
DeviceInfo query_device_info(VkPhysicalDevice physical, uint32_t index);

// Every physical device of `instance`; NotFound with advice when the loader reports none.
Result<std::vector<VkPhysicalDevice>> enumerate_physical_devices(VkInstance instance);

// 0 discrete, 1 integrated, 2 virtual, 3 cpu, 4 other: lower is preferred.
int type_rank(VkPhysicalDeviceType type);

// Case-insensitive substring match ("LLVMPIPE" matches "llvmpipe (LLVM 15.0.6, 256 bits)").
bool name_matches(std::string_view name, std::string_view filter);

// The index into `devices` to use. With a non-empty `filter`, the first usable device whose name
// matches (NotFound listing every device when none does; Unsupported when the match is unusable);
// otherwise the usable device with the lowest type_rank (first in enumeration order on ties).
// `filter_origin` says where the filter came from, for the error text ("SONOVOX_GPU").
Result<size_t> choose_device(const std::vector<DeviceInfo>& devices, std::string_view filter,
                             std::string_view filter_origin);

// "  [0] llvmpipe (LLVM 15.0.6, 256 bits) (cpu, Vulkan 1.4.305, llvmpipe)" one per line.
std::string describe_devices(const std::vector<DeviceInfo>& devices);

}  // namespace sonovox::gpu::device_select_internal
