// Context creation, device info, device choice by name, validation plumbing.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include <catch2/catch_test_macros.hpp>
#include <nlohmann/json.hpp>

#include "gpu_test_util.h"

namespace sg = sonovox::gpu;
using sg::test::make_test_context;

namespace {

// Sets an environment variable for one scope, restoring the old value after.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value != nullptr) {
      setenv(name, value, 1);
    } else {
      unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (old_) {
      setenv(name_, old_->c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

TEST_CASE("a headless Context reports its device", "[vulkan][context]") {
  auto ctx = make_test_context();
  const sg::DeviceInfo& info = ctx.info();
  INFO(info.to_json());

  REQUIRE(ctx.device() != VK_NULL_HANDLE);
  REQUIRE(ctx.queue() != VK_NULL_HANDLE);
  REQUIRE_FALSE(ctx.borrowed());
  CHECK_FALSE(info.name.empty());
  CHECK(info.usable);
  CHECK(VK_API_VERSION_MINOR(info.api_version) + 10 * VK_API_VERSION_MAJOR(info.api_version) >= 12);
  CHECK(info.compute_queue_family == ctx.queue_family());
  CHECK(info.limits.max_storage_buffer_range > 0);
  CHECK(info.limits.max_compute_work_group_count[0] >= 65535);  // the spec minimum
  CHECK(info.limits.max_compute_work_group_invocations >= 128);
  CHECK(info.limits.timestamp_period_ns > 0.0f);
  CHECK(info.validation);
  // Enabled features are exactly the optional ones the device has.
  CHECK(info.enabled.buffer_device_address == info.supported.buffer_device_address);
  CHECK(info.enabled.shader_int16 == info.supported.shader_int16);
  CHECK(info.enabled.shader_int64 == info.supported.shader_int64);
  CHECK(info.enabled.storage_buffer_16bit_access == info.supported.storage_buffer_16bit_access);

  if (info.driver_id == VK_DRIVER_ID_MESA_LLVMPIPE) {  // what CI runs on
    CHECK(info.type == VK_PHYSICAL_DEVICE_TYPE_CPU);
    CHECK(info.type_name() == "cpu");
    CHECK(info.driver_name == "llvmpipe");
    CHECK(info.limits.max_storage_buffer_range == 128ull << 20);
    CHECK(info.limits.max_compute_work_group_count[0] == 65535);
    CHECK(info.enabled.buffer_device_address);
    CHECK(info.enabled.shader_int16);
  }

  // The JSON for `sonovox info --gpu` parses and carries the same values.
  const nlohmann::json j = nlohmann::json::parse(info.to_json());
  CHECK(j.at("name") == info.name);
  CHECK(j.at("type") == info.type_name());
  CHECK(j.at("driver_name") == info.driver_name);
  CHECK(j.at("driver_info") == info.driver_info);
  CHECK(j.at("api_version") == info.api_version_string());
  CHECK(j.at("driver_version") == info.driver_version_string());
  CHECK(j.at("limits").at("max_storage_buffer_range") == info.limits.max_storage_buffer_range);
  CHECK(j.at("limits").at("max_compute_work_group_count").at(0) == info.limits.max_compute_work_group_count[0]);
  CHECK(j.at("limits").at("max_compute_work_group_invocations") == info.limits.max_compute_work_group_invocations);
  CHECK(j.at("limits").at("timestamp_period_ns") == info.limits.timestamp_period_ns);
  CHECK(j.at("features_enabled").at("buffer_device_address") == info.enabled.buffer_device_address);
  CHECK(j.at("validation") == true);

  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("list_devices includes the device a Context picks", "[vulkan][context]") {
  auto devices = SVX_REQUIRE_OK(sg::Context::list_devices());
  REQUIRE_FALSE(devices.empty());
  auto ctx = make_test_context();
  bool found = false;
  for (const sg::DeviceInfo& d : devices) {
    CHECK_FALSE(d.name.empty());
    CHECK_NOTHROW(nlohmann::json::parse(d.to_json()));
    if (d.name == ctx.info().name && d.usable) found = true;
  }
  CHECK(found);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("SONOVOX_GPU forces a device by case-insensitive name, or fails listing devices", "[vulkan][context]") {
  const std::string name = make_test_context().info().name;
  const std::string fragment = upper(name.substr(0, std::min<size_t>(name.size(), 6)));
  {
    ScopedEnv env("SONOVOX_GPU", fragment.c_str());
    auto ctx = make_test_context();
    CHECK(ctx.info().name == name);
    SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
  }
  {
    ScopedEnv env("SONOVOX_GPU", "no-such-gpu-anywhere");
    auto ctx = sg::Context::create({.validation = true});
    REQUIRE_FALSE(ctx.ok());
    INFO(ctx.error().message);
    CHECK(ctx.error().code == sonovox::ErrorCode::NotFound);
    CHECK(ctx.error().message.find("SONOVOX_GPU='no-such-gpu-anywhere'") != std::string::npos);
    CHECK(ctx.error().message.find(name) != std::string::npos);  // the list of available devices
  }
  {
    // ContextDesc::device_filter wins over the environment.
    ScopedEnv env("SONOVOX_GPU", "no-such-gpu-anywhere");
    auto ctx = make_test_context({.device_filter = fragment});
    CHECK(ctx.info().name == name);
    SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
  }
}

TEST_CASE("SONOVOX_VALIDATION sets the default of ContextDesc::validation", "[cpu][context]") {
  {
    ScopedEnv env("SONOVOX_VALIDATION", "1");
    CHECK(sg::ContextDesc{}.validation);
  }
  {
    ScopedEnv env("SONOVOX_VALIDATION", nullptr);
    CHECK_FALSE(sg::ContextDesc{}.validation);
  }
  {
    ScopedEnv env("SONOVOX_VALIDATION", "0");
    CHECK_FALSE(sg::ContextDesc{}.validation);
  }
}

TEST_CASE("validation works without VK_INSTANCE_LAYERS and counts real errors", "[vulkan][context]") {
  ScopedEnv layers("VK_INSTANCE_LAYERS", nullptr);
  ScopedEnv loader_layers("VK_LOADER_LAYERS_ENABLE", nullptr);
  auto ctx = make_test_context();
  REQUIRE(ctx.validation_enabled());
  REQUIRE(ctx.validation_message_count() == 0);

  // A deliberate mistake: a buffer without any usage (VUID-VkBufferCreateInfo-usage-requiredbitmask).
  // The layer reports it and does not pass the call on to the driver.
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = 64;
  info.usage = 0;
  VkBuffer buffer = VK_NULL_HANDLE;
  const VkResult r = vkCreateBuffer(ctx.device(), &info, nullptr, &buffer);
  if (r == VK_SUCCESS && buffer != VK_NULL_HANDLE) vkDestroyBuffer(ctx.device(), buffer, nullptr);
  REQUIRE(ctx.validation_message_count() >= 1);
  const auto messages = ctx.validation_messages();
  REQUIRE_FALSE(messages.empty());
  CHECK(messages[0].find("[error]") != std::string::npos);
  CHECK(messages[0].find("usage") != std::string::npos);

  ctx.clear_validation_messages();
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("a moved Context keeps working and collecting messages", "[vulkan][context]") {
  auto first = make_test_context();
  const VkDevice device = first.device();
  sg::Context second = std::move(first);
  CHECK(second.device() == device);
  CHECK_THROWS_AS(first.device(), std::logic_error);  // NOLINT(bugprone-use-after-move): on purpose

  auto buf = SVX_REQUIRE_OK(sg::Buffer::create(second, {.size = 256, .memory = sg::MemoryKind::DeviceLocal}));
  const uint32_t value = 0xC0FFEEu;
  SVX_REQUIRE_OK(sg::upload(second, buf, &value, sizeof value, 128));
  uint32_t back = 0;
  SVX_REQUIRE_OK(sg::readback(second, buf, &back, sizeof back, 128));
  CHECK(back == value);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(second);
}

namespace {

// A driver json whose library does not exist: what a half-removed GPU driver looks like to the loader.
std::string write_broken_icd_json() {
  const auto dir = std::filesystem::temp_directory_path() / "sonovox_test_icd";
  std::filesystem::create_directories(dir);
  const auto path = dir / "broken_icd.json";
  std::ofstream(path) << R"({"file_format_version": "1.0.0", "ICD": {"library_path": )"
                      << R"("/nonexistent/libvulkan_sonovox_broken.so", "api_version": "1.2.0"}})";
  return path.string();
}

}  // namespace

TEST_CASE("a driver that fails to load neither breaks enumeration nor counts as a validation message",
          "[vulkan][context]") {
  const std::string broken = write_broken_icd_json();
  {
    // Added to the normal drivers (VK_ADD_DRIVER_FILES, loader >= 1.3.207): the working ones still serve.
    ScopedEnv add("VK_ADD_DRIVER_FILES", broken.c_str());
    auto ctx = make_test_context();
    INFO(ctx.validation_report());
    const auto loader = ctx.loader_messages();
    CHECK_FALSE(loader.empty());  // the loader did complain ...
    bool named = false;
    for (const auto& m : loader) named = named || m.find("libvulkan_sonovox_broken") != std::string::npos;
    CHECK(named);
    auto devices = SVX_REQUIRE_OK(sg::Context::list_devices());
    CHECK_FALSE(devices.empty());
    SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);  // ... but that is not a validation message
  }
  {
    // The broken driver alone: a clear error, no crash.
    ScopedEnv only("VK_DRIVER_FILES", broken.c_str());
    ScopedEnv only_old("VK_ICD_FILENAMES", broken.c_str());
    auto ctx = sg::Context::create({.validation = true});
    REQUIRE_FALSE(ctx.ok());
    INFO(ctx.error().message);
    CHECK(ctx.error().code == sonovox::ErrorCode::NotFound);
    CHECK(ctx.error().message.find("driver") != std::string::npos);
    CHECK_FALSE(sg::Context::list_devices().ok());
  }
}

TEST_CASE("validation requested without the layer installed fails clearly", "[vulkan][context]") {
  const auto empty = std::filesystem::temp_directory_path() / "sonovox_test_no_layers";
  std::filesystem::create_directories(empty);
  ScopedEnv layer_path("VK_LAYER_PATH", empty.string().c_str());  // replaces the layer search folders
  auto ctx = sg::Context::create({.validation = true});
  REQUIRE_FALSE(ctx.ok());
  INFO(ctx.error().message);
  CHECK(ctx.error().code == sonovox::ErrorCode::NotFound);
  CHECK(ctx.error().message.find("VK_LAYER_KHRONOS_validation") != std::string::npos);
  auto plain = sg::Context::create({.validation = false});  // without validation the same machine works
  REQUIRE(plain.ok());
  CHECK_FALSE(plain->validation_enabled());
}
