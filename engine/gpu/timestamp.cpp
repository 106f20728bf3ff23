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
  TimestampPool t;
  t.device_ = ctx.device();
  t.pool_ = pool;
  t.max_scopes_ = max_scopes;
  t.period_ns_ = limits.timestamp_period_ns;
  const uint32_t bits = limits.timestamp_valid_bits;
  t.valid_mask_ = (bits == 0 || bits >= 64) ? ~0ull : ((1ull << bits) - 1);
  t.ownership_ = ownership;
  return t;
}

VkQueryPool TimestampPool::release() {
  labels_.clear();
  closed_.clear();
  reset_recorded_ = false;
  return std::exchange(pool_, VK_NULL_HANDLE);
}

TimestampPool::TimestampPool(TimestampPool&& other) noexcept
    : device_(std::exchange(other.device_, VK_NULL_HANDLE)),
      pool_(std::exchange(other.pool_, VK_NULL_HANDLE)),
      max_scopes_(std::exchange(other.max_scopes_, 0)),
      period_ns_(other.period_ns_),
      valid_mask_(other.valid_mask_),
      labels_(std::move(other.labels_)),
      closed_(std::move(other.closed_)),
      reset_recorded_(std::exchange(other.reset_recorded_, false)),
      ownership_(other.ownership_) {
  other.labels_.clear();
  other.closed_.clear();
}

TimestampPool& TimestampPool::operator=(TimestampPool&& other) noexcept {
  if (this != &other) {
    destroy();
    device_ = std::exchange(other.device_, VK_NULL_HANDLE);
    pool_ = std::exchange(other.pool_, VK_NULL_HANDLE);
    max_scopes_ = std::exchange(other.max_scopes_, 0);
    period_ns_ = other.period_ns_;
    valid_mask_ = other.valid_mask_;
    labels_ = std::move(other.labels_);
    closed_ = std::move(other.closed_);
    reset_recorded_ = std::exchange(other.reset_recorded_, false);
    ownership_ = other.ownership_;
    other.labels_.clear();
    other.closed_.clear();
  }
  return *this;
}

TimestampPool::~TimestampPool() { destroy(); }

void TimestampPool::destroy() {
  if (pool_ != VK_NULL_HANDLE && ownership_ == Ownership::Owned) {
    device_.settle();
    vkDestroyQueryPool(device_, pool_, nullptr);
  }
  pool_ = VK_NULL_HANDLE;
}

void TimestampPool::reset(VkCommandBuffer cmd) {
  SVX_CHECK(pool_ != VK_NULL_HANDLE, "reset() on an empty TimestampPool");
  vkCmdResetQueryPool(cmd, pool_, 0, 2 * max_scopes_);
  labels_.clear();
  closed_.clear();
  reset_recorded_ = true;
}

uint32_t TimestampPool::begin(VkCommandBuffer cmd, std::string_view label) {
  SVX_CHECK(reset_recorded_, "TimestampPool::begin() before reset() was recorded");
  SVX_CHECK(labels_.size() < max_scopes_, "TimestampPool has room for ", max_scopes_, " scopes; '", label,
            "' is one more");
  const auto scope = static_cast<uint32_t>(labels_.size());
  labels_.emplace_back(label);
  closed_.push_back(false);
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, pool_, 2 * scope);
  return scope;
}

void TimestampPool::end(VkCommandBuffer cmd, uint32_t scope) {
  SVX_CHECK(scope < labels_.size() && !closed_[scope], "TimestampPool::end(", scope, ") of a scope not open");
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool_, 2 * scope + 1);
  closed_[scope] = true;
}

Result<std::vector<StageTiming>> TimestampPool::read() const {
  std::vector<StageTiming> out;
  if (labels_.empty()) return out;
  for (size_t i = 0; i < closed_.size(); ++i) {
    if (!closed_[i]) return fail(ErrorCode::InvalidArgument, "timestamp scope '", labels_[i], "' was never ended");
  }
  const auto n = static_cast<uint32_t>(2 * labels_.size());
  std::vector<uint64_t> ticks(n);
  // WAIT: the submission is expected to be finished; this only guards against reading too early.
  SVX_VK_TRY(vkGetQueryPoolResults(device_, pool_, 0, n, n * sizeof(uint64_t), ticks.data(), sizeof(uint64_t),
                                   VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
             "vkGetQueryPoolResults (timestamps)");
  out.reserve(labels_.size());
  for (size_t i = 0; i < labels_.size(); ++i) {
    const uint64_t t0 = ticks[2 * i] & valid_mask_;
    const uint64_t t1 = ticks[2 * i + 1] & valid_mask_;
    const uint64_t delta = (t1 - t0) & valid_mask_;  // survives one wrap of a narrow counter
    out.push_back({labels_[i], static_cast<double>(delta) * period_ns_ * 1e-6});
  }
  return out;
}

Result<double> TimestampPool::milliseconds(uint32_t scope) const {
  if (scope >= labels_.size()) {
    return fail(ErrorCode::InvalidArgument, "timestamp scope ", scope, " does not exist (", labels_.size(), " recorded)");
  }
  Result<std::vector<StageTiming>> all = read();
  if (!all) return all.error();
  return (*all)[scope].ms;
}

}  // namespace sonovox::gpu
