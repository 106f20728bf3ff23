#pragma once
// TimestampPool: GPU timing of named stages, in milliseconds.
//
//   auto timer = TimestampPool::create(ctx, 8);          // up to 8 stages per submission
//   ctx.submit_and_wait([&](VkCommandBuffer cmd) {
//     timer->reset(cmd);                                  // once, before the first scope
//     uint32_t s = timer->begin(cmd, "fill");  ...dispatches...  timer->end(cmd, s);
//   });
//   auto stages = timer->read();                          // [{"fill", 0.42 ms}]
//
// Ticks are converted with limits().timestamp_period_ns and masked to timestamp_valid_bits.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <vulkan/vulkan.h>

#include "sonovox/gpu/device_object.h"
#include "sonovox/gpu/ownership.h"
#include "sonovox/result.h"

namespace sonovox::gpu {

class Context;

struct StageTiming {
  std::string label;
  double ms = 0.0;
};

class TimestampPool {
 public:
  // Unsupported when the compute queue has no timestamps (timestampValidBits == 0).
  static Result<TimestampPool> create(const Context& ctx, uint32_t max_scopes);
  // Uses an existing VK_QUERY_TYPE_TIMESTAMP pool of at least 2 * max_scopes queries.
  static TimestampPool wrap(const Context& ctx, VkQueryPool pool, uint32_t max_scopes,
                            Ownership ownership = Ownership::Borrowed);

  // Move-only (device_object.h).
  VkQueryPool release() { return s_.release().pool; }  // the caller destroys the pool; this becomes empty
  explicit operator bool() const { return s_->pool != VK_NULL_HANDLE; }
  VkQueryPool handle() const { return s_->pool; }
  uint32_t max_scopes() const { return s_->max_scopes; }
  uint32_t scope_count() const { return static_cast<uint32_t>(s_->labels.size()); }

  // Records the reset of every query and forgets earlier scopes. Precondition: outside a render pass.
  void reset(VkCommandBuffer cmd);
  // Opens a scope (timestamp after the previous commands start) and returns its id.
  // Precondition: reset() recorded, fewer than max_scopes() scopes open.
  uint32_t begin(VkCommandBuffer cmd, std::string_view label);
  // Closes the scope (timestamp after the previous commands finish).
  void end(VkCommandBuffer cmd, uint32_t scope);

  // After the submission finished: one entry per scope, in begin() order.
  Result<std::vector<StageTiming>> read() const;
  Result<double> milliseconds(uint32_t scope) const;

 private:
  struct State {
    DeviceRef device;
    VkQueryPool pool = VK_NULL_HANDLE;
    Ownership ownership = Ownership::Owned;
    uint32_t max_scopes = 0;
    double period_ns = 1.0;
    uint64_t valid_mask = ~0ull;
    std::vector<std::string> labels;
    std::vector<bool> closed;
    bool reset_recorded = false;
    void destroy() const {
      if (pool != VK_NULL_HANDLE) vkDestroyQueryPool(device, pool, nullptr);
    }
  };
  Unique<State> s_;
};

}  // namespace sonovox::gpu
