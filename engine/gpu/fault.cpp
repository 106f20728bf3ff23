// Fault injection for the engine's allocations and submissions (sonovox/gpu/fault.h).
#include "sonovox/gpu/fault.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace sonovox::gpu {
namespace {

struct FaultPlan {
  long alloc_at = 0;   // 1-based call number; 0: never
  long submit_at = 0;
  std::string alloc_named;  // non-empty: fail the first allocation whose name contains it
};

FaultPlan parse_plan() {
  FaultPlan plan;
  const char* env = std::getenv("SONOVOX_GPU_FAULT");
  if (env == nullptr || *env == '\0') return plan;
  const std::string s(env);
  const size_t colon = s.find(':');
  char* end = nullptr;
  const long n = colon == std::string::npos ? 0 : std::strtol(s.c_str() + colon + 1, &end, 10);
  const bool number = colon != std::string::npos && end != nullptr && *end == '\0' && n > 0;
  if (colon != std::string::npos && colon + 1 < s.size() && s.compare(0, colon, "alloc-named") == 0) {
    plan.alloc_named = s.substr(colon + 1);
  } else if (number && s.compare(0, colon, "alloc") == 0) {
    plan.alloc_at = n;
  } else if (number && s.compare(0, colon, "submit") == 0) {
    plan.submit_at = n;
  } else {
    std::fprintf(stderr,
                 "sonovox: ignoring SONOVOX_GPU_FAULT='%s' (expected alloc:N, alloc-named:TEXT or submit:N, "
                 "N >= 1)\n",
                 env);
  }
  return plan;
}

const FaultPlan& plan() {
  static const FaultPlan p = parse_plan();
  return p;
}

std::atomic<long> g_allocs{0}, g_submits{0};
std::atomic<bool> g_named_done{false};

}  // namespace

VkResult allocate_memory(VkDevice device, const VkMemoryAllocateInfo* info, VkDeviceMemory* memory,
                         const char* name) {
  if (plan().alloc_at > 0 && g_allocs.fetch_add(1) + 1 == plan().alloc_at) return VK_ERROR_OUT_OF_DEVICE_MEMORY;
  if (!plan().alloc_named.empty() && name != nullptr && std::strstr(name, plan().alloc_named.c_str()) != nullptr &&
      !g_named_done.exchange(true))
    return VK_ERROR_OUT_OF_DEVICE_MEMORY;
  return vkAllocateMemory(device, info, nullptr, memory);
}

VkResult queue_submit(VkQueue queue, uint32_t count, const VkSubmitInfo* submits, VkFence fence) {
  if (plan().submit_at > 0 && g_submits.fetch_add(1) + 1 >= plan().submit_at) return VK_ERROR_DEVICE_LOST;
  return vkQueueSubmit(queue, count, submits, fence);
}

}  // namespace sonovox::gpu
