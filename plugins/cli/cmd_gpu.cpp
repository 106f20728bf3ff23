// sonovox info --gpu [--json]: the Vulkan device (and driver) sonovox would use, and every device seen.
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "sonovox/gpu/context.h"

namespace sonovox::cli {

int gpu_info_command(bool json) {
  auto ctx = gpu::Context::create();
  if (!ctx) return report("info --gpu", ctx.error());
  const gpu::DeviceInfo& d = ctx->info();
  auto devices = gpu::Context::list_devices();
  if (json) {
    nlohmann::json j;
    j["selected"] = nlohmann::json::parse(d.to_json());
    j["devices"] = nlohmann::json::array();
    if (devices) {
      for (const auto& dev : *devices) j["devices"].push_back(nlohmann::json::parse(dev.to_json()));
    }
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "device        " << d.name << " (" << d.type_name() << ")\n"
            << "driver        " << d.driver_name << " " << d.driver_info << " (" << d.driver_version_string() << ")\n"
            << "vulkan        " << d.api_version_string() << "\n"
            << "validation    " << (d.validation ? "on" : "off") << "\n"
            << "storage range " << d.limits.max_storage_buffer_range / (1024 * 1024) << " MiB per binding\n"
            << "groups        " << d.limits.max_compute_work_group_count[0] << " max along x, "
            << d.limits.max_compute_work_group_invocations << " invocations per group\n"
            << "timestamps    " << d.limits.timestamp_period_ns << " ns per tick\n";
  if (devices) {
    std::cout << "all devices\n";
    for (const auto& dev : *devices) {
      std::cout << "  [" << dev.index << "] " << dev.name << " (" << dev.type_name() << ")"
                << (dev.usable ? "" : " unusable: " + dev.unusable_reason) << "\n";
    }
  }
  return 0;
}

}  // namespace sonovox::cli
