// CommandPool, Fence, submission and barriers; Context::submit_and_wait.
#include "sonovox/gpu/command.h"
#include "sonovox/gpu/fault.h"

#include <utility>

#include "context_impl.h"
#include "sonovox/gpu/context.h"
#include "vk_util.h"

namespace sonovox::gpu {

// --- CommandPool ---------------------------------------------------------------------------------

Result<CommandPool> CommandPool::create(const Context& ctx, bool transient) {
  VkCommandPoolCreateInfo info{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT |
               (transient ? VK_COMMAND_POOL_CREATE_TRANSIENT_BIT : 0);
  info.queueFamilyIndex = ctx.queue_family();
  return create_owned<CommandPool, VkCommandPool>(ctx.device(), vkCreateCommandPool, info, "vkCreateCommandPool");
}

CommandPool CommandPool::wrap(VkDevice device, VkCommandPool pool, Ownership ownership) {
  CommandPool p;
  p.pool_ = decltype(p.pool_)::wrap(device, pool, ownership);
  return p;
}

Result<VkCommandBuffer> CommandPool::allocate() {
  SVX_CHECK(pool_, "allocate() on an empty CommandPool");
  VkCommandBufferAllocateInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  info.commandPool = pool_.handle();
  info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  info.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  SVX_VK_TRY(vkAllocateCommandBuffers(pool_.device(), &info, &cmd), "vkAllocateCommandBuffers");
  return cmd;
}

void CommandPool::free(VkCommandBuffer cmd) {
  if (cmd != VK_NULL_HANDLE && pool_) vkFreeCommandBuffers(pool_.device(), pool_.handle(), 1, &cmd);
}

Status CommandPool::reset() {
  SVX_VK_TRY(vkResetCommandPool(pool_.device(), pool_.handle(), 0), "vkResetCommandPool");
  return ok_status();
}

// --- Fence ---------------------------------------------------------------------------------------

Result<Fence> Fence::create(const Context& ctx, bool signaled) {
  VkFenceCreateInfo info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  info.flags = signaled ? VK_FENCE_CREATE_SIGNALED_BIT : 0;
  return create_owned<Fence, VkFence>(ctx.device(), vkCreateFence, info, "vkCreateFence");
}

Fence Fence::wrap(VkDevice device, VkFence fence, Ownership ownership) {
  Fence f;
  f.fence_ = decltype(f.fence_)::wrap(device, fence, ownership);
  return f;
}

Status Fence::wait(std::chrono::nanoseconds timeout) const {
  const VkFence handle = fence_.handle();
  const VkResult r = vkWaitForFences(fence_.device(), 1, &handle, VK_TRUE, static_cast<uint64_t>(timeout.count()));
  if (r == VK_TIMEOUT) {
    fence_.device_ref().mark_pending();  // whatever uses the work's objects waits for it before freeing them
    const double s = std::chrono::duration<double>(timeout).count();
    return fail(ErrorCode::Timeout, "GPU work did not finish within ", s, " s (the submit timeout: ContextDesc::"
                "submit_timeout, env SONOVOX_GPU_TIMEOUT=SECONDS; a heavy job on a busy CPU driver may need more)");
  }
  SVX_VK_TRY(r, "vkWaitForFences");
  return ok_status();
}

Result<bool> Fence::signaled() const {
  const VkResult r = vkGetFenceStatus(fence_.device(), fence_.handle());
  if (r == VK_SUCCESS) return true;
  if (r == VK_NOT_READY) return false;
  return vk_fail(r, "vkGetFenceStatus");
}

Status Fence::reset() {
  const VkFence handle = fence_.handle();
  SVX_VK_TRY(vkResetFences(fence_.device(), 1, &handle), "vkResetFences");
  return ok_status();
}

// --- recording and submission --------------------------------------------------------------------

Status begin(VkCommandBuffer cmd) {
  VkCommandBufferBeginInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  SVX_VK_TRY(vkBeginCommandBuffer(cmd, &info), "vkBeginCommandBuffer");
  return ok_status();
}

Status end(VkCommandBuffer cmd) {
  SVX_VK_TRY(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
  return ok_status();
}

Status submit(const Context& ctx, VkCommandBuffer cmd, VkFence fence) {
  VkSubmitInfo info{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  info.commandBufferCount = 1;
  info.pCommandBuffers = &cmd;
  SVX_VK_TRY(queue_submit(ctx.queue(), 1, &info, fence), "vkQueueSubmit");
  return ok_status();
}

namespace {
void memory_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
                    VkPipelineStageFlags dst_stage, VkAccessFlags dst_access) {
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  barrier.srcAccessMask = src_access;
  barrier.dstAccessMask = dst_access;
  vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}
}  // namespace

void compute_barrier(VkCommandBuffer cmd) {
  memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                 VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
}

void full_barrier(VkCommandBuffer cmd) {
  memory_barrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_WRITE_BIT,
                 VK_PIPELINE_STAGE_ALL_COMMANDS_BIT | VK_PIPELINE_STAGE_HOST_BIT,
                 VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT | VK_ACCESS_HOST_READ_BIT);
}

Status Context::submit_and_wait_impl(const std::function<Status(VkCommandBuffer)>& record) {
  SVX_CHECK(impl_ != nullptr, "submit_and_wait() on a moved-from Context");
  Impl& im = *impl_;
  if (im.submit_pending) {
    // The last submission timed out; its command buffer may still be executing.
    im.settle();
    if (im.submit_pending) return fail(ErrorCode::DeviceLost, "vkQueueWaitIdle failed after an earlier timeout");
  }
  VkCommandBuffer cmd = im.submit_cmd;
  SVX_VK_TRY(vkResetCommandBuffer(cmd, 0), "vkResetCommandBuffer");
  if (Status s = begin(cmd); !s) return s;
  Status recorded = record(cmd);
  full_barrier(cmd);  // writes -> host reads and later submissions
  if (Status s = end(cmd); !s) return s;
  if (!recorded) return recorded;
  SVX_VK_TRY(vkResetFences(im.device, 1, &im.submit_fence), "vkResetFences");
  if (Status s = submit(*this, cmd, im.submit_fence); !s) return s;
  const Fence fence = Fence::wrap(im.device, im.submit_fence, Ownership::Borrowed);  // marks pending on timeout
  return fence.wait(im.submit_timeout);
}

}  // namespace sonovox::gpu
