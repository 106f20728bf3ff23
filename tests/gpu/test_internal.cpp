// CPU-only tests of engine/gpu internals: dispatch splitting, device choice, memory-type choice, the
// shared-struct layout. No Vulkan device needed.
#include <algorithm>
#include <random>
#include <vector>

#include <catch2/catch_test_macros.hpp>

#include "device_select.h"
#include "sonovox/gpu/dispatch.h"
#include "sonovox/gpu/shared.h"
#include "vk_util.h"

namespace sg = sonovox::gpu;
using sg::dispatch_internal::plan_1d;

namespace {

// Checks the pieces tile [0, count) in order without gaps, each within the group limit.
void check_plan(uint32_t count, uint32_t local, uint32_t max_groups) {
  const auto pieces = plan_1d(count, local, max_groups);
  uint64_t next = 0;
  for (const auto& p : pieces) {
    REQUIRE(p.base == next);
    REQUIRE(p.groups >= 1);
    REQUIRE(p.groups <= max_groups);
    next += static_cast<uint64_t>(p.groups) * local;
  }
  REQUIRE(next >= count);
  REQUIRE(next < static_cast<uint64_t>(count) + local);  // no whole group past the end
  const uint64_t groups = (static_cast<uint64_t>(count) + local - 1) / local;
  REQUIRE(pieces.size() == (groups + max_groups - 1) / max_groups);
}

sg::DeviceInfo fake(const char* name, VkPhysicalDeviceType type, bool usable = true) {
  sg::DeviceInfo d;
  d.name = name;
  d.type = type;
  d.usable = usable;
  d.api_version = VK_API_VERSION_1_3;
  if (!usable) d.unusable_reason = "supports Vulkan 1.1.0, sonovox needs 1.2";
  return d;
}

}  // namespace

TEST_CASE("plan_1d splits exactly at the work-group count limit", "[cpu][dispatch]") {
  REQUIRE(plan_1d(0, 64, 65535).empty());
  {
    const auto p = plan_1d(200000, 64, 65535);
    REQUIRE(p.size() == 1);
    REQUIRE(p[0].groups == 3125);
  }
  {
    const auto p = plan_1d(65535u * 64u, 64, 65535);  // exactly the limit: one dispatch
    REQUIRE(p.size() == 1);
    REQUIRE(p[0].groups == 65535);
  }
  {
    const auto p = plan_1d(65535u * 64u + 1u, 64, 65535);  // one element more: two
    REQUIRE(p.size() == 2);
    REQUIRE(p[1].base == 65535u * 64u);
    REQUIRE(p[1].groups == 1);
  }
  check_plan(200003, 1, 65535);
  check_plan(UINT32_MAX - 1024, 1024, 65535);
  std::mt19937 rng(7);
  for (int i = 0; i < 200; ++i) {
    const uint32_t count = rng() % 5'000'000;
    const uint32_t local = 1 + rng() % 1024;
    const uint32_t max_groups = 1 + rng() % 70000;
    check_plan(count, local, max_groups);
  }
}

TEST_CASE("device choice prefers discrete, then integrated, virtual, cpu", "[cpu][context]") {
  namespace ds = sg::device_select_internal;
  std::vector<sg::DeviceInfo> devices = {
      fake("llvmpipe (LLVM 15.0.6, 256 bits)", VK_PHYSICAL_DEVICE_TYPE_CPU),
      fake("Virtio-GPU Venus", VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU),
      fake("Intel(R) UHD Graphics 770", VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU),
      fake("NVIDIA GeForce RTX 4090", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU),
  };
  for (uint32_t i = 0; i < devices.size(); ++i) devices[i].index = i;

  REQUIRE(ds::choose_device(devices, "", "SONOVOX_GPU").value() == 3);
  devices[3].usable = false;
  devices[3].unusable_reason = "has no compute queue";
  REQUIRE(ds::choose_device(devices, "", "SONOVOX_GPU").value() == 2);
  devices[2].usable = false;
  REQUIRE(ds::choose_device(devices, "", "SONOVOX_GPU").value() == 1);
  devices[1].usable = false;
  REQUIRE(ds::choose_device(devices, "", "SONOVOX_GPU").value() == 0);

  // The filter is a case-insensitive substring.
  REQUIRE(ds::choose_device(devices, "LLVMPIPE", "SONOVOX_GPU").value() == 0);
  REQUIRE(ds::name_matches("NVIDIA GeForce RTX 4090", "rtx"));
  REQUIRE_FALSE(ds::name_matches("llvmpipe", "nvidia"));

  // No match: NotFound, naming where the filter came from and every device.
  auto none = ds::choose_device(devices, "radeon", "SONOVOX_GPU");
  REQUIRE_FALSE(none.ok());
  CHECK(none.error().code == sonovox::ErrorCode::NotFound);
  CHECK(none.error().message.find("SONOVOX_GPU='radeon'") != std::string::npos);
  for (const auto& d : devices) CHECK(none.error().message.find(d.name) != std::string::npos);

  // A match that cannot be used says why.
  auto unusable = ds::choose_device(devices, "geforce", "SONOVOX_GPU");
  REQUIRE_FALSE(unusable.ok());
  CHECK(unusable.error().code == sonovox::ErrorCode::Unsupported);
  CHECK(unusable.error().message.find("has no compute queue") != std::string::npos);

  // Nothing usable at all.
  devices[0].usable = false;
  REQUIRE_FALSE(ds::choose_device(devices, "", "SONOVOX_GPU").ok());
}

TEST_CASE("memory-type choice honours required flags and avoids extra ones", "[cpu][buffer]") {
  VkPhysicalDeviceMemoryProperties props{};
  props.memoryTypeCount = 3;
  props.memoryTypes[0].propertyFlags = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                       VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;  // the small BAR window
  props.memoryTypes[1].propertyFlags = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
  props.memoryTypes[2].propertyFlags = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT |
                                       VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
  const VkMemoryPropertyFlags host = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  CHECK(sg::find_memory_type(props, 0b111, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0) == 1);
  CHECK(sg::find_memory_type(props, 0b101, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0) == 0);  // type 1 not allowed
  CHECK(sg::find_memory_type(props, 0b111, host, VK_MEMORY_PROPERTY_HOST_CACHED_BIT) == 2);
  CHECK(sg::find_memory_type(props, 0b010, host, 0) == UINT32_MAX);
}

TEST_CASE("shared structs have their std430 layout", "[cpu][shared]") {
  // The real check is the static_asserts in sonovox/gpu/shared.h; this keeps the values visible.
  using namespace sg::shader;
  STATIC_REQUIRE(sizeof(DispatchBase) == 16);
  STATIC_REQUIRE(sizeof(TestFillPush) == 32);
  STATIC_REQUIRE(offsetof(TestSaxpyPush, scale) == 16);
  STATIC_REQUIRE(kSpecLocalSizeX == 0u);
  CHECK(std::string(sg::vk_result_name(VK_ERROR_DEVICE_LOST)) == "VK_ERROR_DEVICE_LOST");
  CHECK(sg::vk_error_code(VK_ERROR_OUT_OF_DEVICE_MEMORY) == sonovox::ErrorCode::OutOfMemory);
}
