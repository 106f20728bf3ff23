// TimestampPool: labelled begin/end timestamp pairs converted to milliseconds.
#include "sonovox/gpu/timestamp.h"

#include <utility>

#include "sonovox/gpu/context.h"
#include "vk_util.h"

namespace sonovox::gpu {

Result<TimestampPool> TimestampPool::create(const Context& ctx, uint32_t max_scopes) {
  if (max_scopes == 0) return fail(ErrorCode::InvalidArgument, "TimestampPool::create: max_scopes is 0");
  const DeviceLimits& limits = ctx.limits();
  if (limits.timestamp_valid_bits == 0 || limits.timestamp_period_ns <= 0.0f) {
    return fail(ErrorCode::Unsupported, "TimestampPool: queue family ", ctx.queue_family(), " of '",
                ctx.info().name, "' has no timestamp support (timestampValidBits = ",
                limits.timestamp_valid_bits, ")");
  }
  VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
  info.queryType = VK_QUERY_TYPE_TIMESTAMP;
  info.queryCount = 2 * max_scopes;
  VkQueryPool pool = VK_NULL_HANDLE;
  SVX_VK_TRY(vkCreateQueryPool(ctx.device(), &info, nullptr, &pool), "vkCreateQueryPool (timestamps)");
  return wrap(ctx, pool, max_scopes, Ownership::Owned);
}

TimestampPool TimestampPool::wrap(const Context& ctx, VkQueryPool pool, uint32_t max_scopes, Ownership ownership) {
  const DeviceLimits& limits = ctx.limits();
  const uint32_t bits = limits.timestamp_valid_bits;
  TimestampPool t;
  t.s_ = Unique<State>(State{ctx.device(), pool, ownership, max_scopes, limits.timestamp_period_ns,
                             (bits == 0 || bits >= 64) ? ~0ull : ((1ull << bits) - 1)});
  return t;
}

void TimestampPool::reset(VkCommandBuffer cmd) {
  SVX_CHECK(s_->pool != VK_NULL_HANDLE, "reset() on an empty TimestampPool");
  vkCmdResetQueryPool(cmd, s_->pool, 0, 2 * s_->max_scopes);
  s_->labels.clear();
  s_->closed.clear();
  s_->reset_recorded = true;
}

uint32_t TimestampPool::begin(VkCommandBuffer cmd, std::string_view label) {
  SVX_CHECK(s_->reset_recorded, "TimestampPool::begin() before reset() was recorded");
  SVX_CHECK(s_->labels.size() < s_->max_scopes, "TimestampPool has room for ", s_->max_scopes, " scopes; '", label,
            "' is one more");
  const auto scope = static_cast<uint32_t>(s_->labels.size());
  s_->labels.emplace_back(label);
  s_->closed.push_back(false);
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, s_->pool, 2 * scope);
  return scope;
}

void TimestampPool::end(VkCommandBuffer cmd, uint32_t scope) {
  SVX_CHECK(scope < s_->labels.size() && !s_->closed[scope], "TimestampPool::end(", scope, ") of a scope not open");
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, s_->pool, 2 * scope + 1);
  s_->closed[scope] = true;
}

Result<std::vector<StageTiming>> TimestampPool::read() const {
  std::vector<StageTiming> out;
  if (s_->labels.empty()) return out;
  for (size_t i = 0; i < s_->closed.size(); ++i) {
    if (!s_->closed[i]) return fail(ErrorCode::InvalidArgument, "timestamp scope '", s_->labels[i], "' was never ended");
  }
  const auto n = static_cast<uint32_t>(2 * s_->labels.size());
  std::vector<uint64_t> ticks(n);
  // WAIT: the submission is expected to be finished; this only guards against reading too early.
  SVX_VK_TRY(vkGetQueryPoolResults(s_->device, s_->pool, 0, n, n * sizeof(uint64_t), ticks.data(), sizeof(uint64_t),
                                   VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
             "vkGetQueryPoolResults (timestamps)");
  out.reserve(s_->labels.size());
  for (size_t i = 0; i < s_->labels.size(); ++i) {
    const uint64_t t0 = ticks[2 * i] & s_->valid_mask;
    const uint64_t t1 = ticks[2 * i + 1] & s_->valid_mask;
    const uint64_t delta = (t1 - t0) & s_->valid_mask;  // survives one wrap of a narrow counter
    out.push_back({s_->labels[i], static_cast<double>(delta) * s_->period_ns * 1e-6});
  }
  return out;
}

Result<double> TimestampPool::milliseconds(uint32_t scope) const {
  if (scope >= s_->labels.size()) {
    return fail(ErrorCode::InvalidArgument, "timestamp scope ", scope, " does not exist (", s_->labels.size(), " recorded)");
  }
  Result<std::vector<StageTiming>> all = read();
  if (!all) return all.error();
  return (*all)[scope].ms;
}

}  // namespace sonovox::gpu
