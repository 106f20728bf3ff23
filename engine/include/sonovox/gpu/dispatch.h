#pragma once
// dispatch_1d: one element per invocation over `count` elements, whatever the device's group limit.
//
// When ceil(count / local_size) exceeds limits().max_compute_work_group_count[0] (65535 on most
// devices) the launch is split into several vkCmdDispatch calls. Before each one, dispatch_1d writes a
// shader::DispatchBase {base, count, 0, 0} (16 bytes, sonovox_shared.h) into the push constants at
// `push_offset`; the shader computes `uint i = base + gl_GlobalInvocationID.x; if (i >= count) return;`.
// The caller pushes its own parameters (the rest of the push block) and binds pipeline and set first.
// No barrier between the pieces: they touch disjoint elements.
#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include "sonovox/result.h"

namespace sonovox::gpu {

class ComputePipeline;
class Context;

// Returns the number of vkCmdDispatch calls recorded (0 when count == 0).
// InvalidArgument when local_size is 0 or above the device's limits, when the pipeline's push range
// does not hold 16 bytes at push_offset, or when count + local_size overflows 32 bits.
Result<uint32_t> dispatch_1d(const Context& ctx, VkCommandBuffer cmd, const ComputePipeline& pipeline,
                             uint32_t count, uint32_t local_size, uint32_t push_offset = 0);

namespace dispatch_internal {

struct Piece {
  uint32_t base;    // first element
  uint32_t groups;  // workgroups of this vkCmdDispatch
};
// The pieces dispatch_1d records: each at most max_groups groups, together covering [0, count).
std::vector<Piece> plan_1d(uint32_t count, uint32_t local_size, uint32_t max_groups);

}  // namespace dispatch_internal
}  // namespace sonovox::gpu
