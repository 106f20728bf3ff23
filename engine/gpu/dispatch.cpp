// dispatch_1d: split launches beyond maxComputeWorkGroupCount[0].
#include "sonovox/gpu/dispatch.h"

#include <algorithm>

#include "sonovox/gpu/context.h"
#include "sonovox/gpu/pipeline.h"
#include "sonovox/gpu/shared.h"

namespace sonovox::gpu {

namespace dispatch_internal {

std::vector<Piece> plan_1d(uint32_t count, uint32_t local_size, uint32_t max_groups) {
  SVX_CHECK(local_size > 0 && max_groups > 0, "plan_1d needs local_size and max_groups > 0");
  std::vector<Piece> pieces;
  const uint64_t groups_total = (static_cast<uint64_t>(count) + local_size - 1) / local_size;
  for (uint64_t g = 0; g < groups_total; g += max_groups) {
    const uint64_t groups = std::min<uint64_t>(max_groups, groups_total - g);
    pieces.push_back({static_cast<uint32_t>(g * local_size), static_cast<uint32_t>(groups)});
  }
  return pieces;
}

}  // namespace dispatch_internal

Result<uint32_t> dispatch_1d(const Context& ctx, VkCommandBuffer cmd, const ComputePipeline& pipeline,
                             uint32_t count, uint32_t local_size, uint32_t push_offset) {
  const DeviceLimits& limits = ctx.limits();
  if (local_size == 0 || local_size > limits.max_compute_work_group_size[0] ||
      local_size > limits.max_compute_work_group_invocations) {
    return fail(ErrorCode::InvalidArgument, "dispatch_1d: local_size ", local_size, " must be in [1, ",
                std::min(limits.max_compute_work_group_size[0], limits.max_compute_work_group_invocations), "]");
  }
  if (push_offset % 4 != 0 || push_offset + sizeof(shader::DispatchBase) > pipeline.push_constant_size()) {
    return fail(ErrorCode::InvalidArgument, "dispatch_1d: the pipeline's push range (", pipeline.push_constant_size(),
                " bytes) has no room for the 16-byte DispatchBase at offset ", push_offset);
  }
  if (static_cast<uint64_t>(count) + local_size > UINT32_MAX) {
    return fail(ErrorCode::InvalidArgument, "dispatch_1d: ", count, " elements leave no room for 32-bit indices");
  }
  const uint32_t max_groups = limits.max_compute_work_group_count[0];
  const std::vector<dispatch_internal::Piece> pieces = dispatch_internal::plan_1d(count, local_size, max_groups);
  for (const dispatch_internal::Piece& p : pieces) {
    const shader::DispatchBase base{p.base, count, 0, 0};
    pipeline.push(cmd, base, push_offset);
    vkCmdDispatch(cmd, p.groups, 1, 1);
  }
  return static_cast<uint32_t>(pieces.size());
}

}  // namespace sonovox::gpu
