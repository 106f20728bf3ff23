// DeviceRef and the registry of live Contexts (see sonovox/gpu/device_ref.h); the submit timeout setting.
#include "sonovox/gpu/device_ref.h"

#include <cmath>
#include <algorithm>
#include <cstdlib>
#include <optional>
#include <string>
#include <unordered_map>

#include "context_impl.h"

namespace sonovox::gpu {
namespace device_registry {
namespace {
std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
std::unordered_map<VkDevice, std::weak_ptr<DeviceLife>>& registry() {
  static auto* map = new std::unordered_map<VkDevice, std::weak_ptr<DeviceLife>>();  // never destroyed:
  return *map;  // objects released by static destructors may still look it up
}
}  // namespace

void add(VkDevice device, const std::shared_ptr<DeviceLife>& life) {
  if (device == VK_NULL_HANDLE) return;
  std::lock_guard lock(registry_mutex());
  registry()[device] = life;
}

std::shared_ptr<DeviceLife> find(VkDevice device) {
  if (device == VK_NULL_HANDLE) return nullptr;
  std::lock_guard lock(registry_mutex());
  auto it = registry().find(device);
  return it == registry().end() ? nullptr : it->second.lock();
}

void remove(VkDevice device, const DeviceLife* life) {
  if (device == VK_NULL_HANDLE) return;
  std::lock_guard lock(registry_mutex());
  auto it = registry().find(device);
  // Only this Context's entry: two Contexts may wrap one borrowed device, and the entry then names the
  // newer (a destroyed one's weak_ptr has expired).
  if (it != registry().end()) {
    std::shared_ptr<DeviceLife> held = it->second.lock();
    if (held == nullptr || held.get() == life) registry().erase(it);
  }
}
}  // namespace device_registry

void DeviceLife::settle() {
  if (!submit_pending.load()) return;
  std::lock_guard lock(queue_mutex);
  if (!submit_pending.load()) return;
  // Success or a lost device both mean nothing of ours runs any more. Any other failure (out of memory)
  // leaves the flag set, and the next settle waits again.
  const VkResult r = owns_device ? vkDeviceWaitIdle(device) : vkQueueWaitIdle(queue);
  if (r == VK_SUCCESS || r == VK_ERROR_DEVICE_LOST) submit_pending.store(false);
}

DeviceRef::DeviceRef(VkDevice device) : device_(device), life_(device_registry::find(device)) {}

void DeviceRef::settle() const {
  if (life_) life_->settle();
}

void DeviceRef::mark_pending() const {
  if (life_) life_->submit_pending.store(true);
}

std::optional<std::chrono::milliseconds> parse_timeout_seconds(const char* text) {
  if (text == nullptr || *text == '\0') return std::nullopt;
  char* end = nullptr;
  const double s = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(s) || s <= 0.0 || s > 1e7) return std::nullopt;
  return std::chrono::milliseconds(std::max<long long>(1, static_cast<long long>(std::llround(s * 1000.0))));
}

std::chrono::milliseconds submit_timeout_from_env() {
  return parse_timeout_seconds(std::getenv("SONOVOX_GPU_TIMEOUT")).value_or(kDefaultSubmitTimeout);
}

}  // namespace sonovox::gpu
