#pragma once
// CommandPool, Fence and the barriers compute work needs. For the common "record, submit, wait" case use
// Context::submit_and_wait(record) instead; these are for work that overlaps the CPU.
//
//   auto pool = CommandPool::create(ctx);           auto fence = Fence::create(ctx);
//   auto cmd = pool->allocate();                     begin(*cmd); ...record...; end(*cmd);
//   submit(ctx, *cmd, *fence);  ...CPU work...       fence->wait();
#include <chrono>
#include <cstdint>

#include <vulkan/vulkan.h>

#include "sonovox/gpu/device_object.h"
#include "sonovox/gpu/ownership.h"
#include "sonovox/result.h"

namespace sonovox::gpu {

class Context;

class CommandPool {
 public:
  // A pool on the context's queue family. `transient`: buffers are short-lived (one-shot submits).
  static Result<CommandPool> create(const Context& ctx, bool transient = true);
  static CommandPool wrap(VkDevice device, VkCommandPool pool, Ownership ownership = Ownership::Borrowed);


  // Move-only (device_object.h). Destruction frees its command buffers; they must not be pending on the GPU.
  VkCommandPool release() { return pool_.release(); }
  explicit operator bool() const { return static_cast<bool>(pool_); }
  VkCommandPool handle() const { return pool_.handle(); }

  Result<VkCommandBuffer> allocate();  // a primary command buffer, individually resettable
  void free(VkCommandBuffer cmd);
  Status reset();                      // resets every buffer of the pool

 private:
  DeviceObject<VkCommandPool, &vkDestroyCommandPool> pool_;
};

class Fence {
 public:
  static Result<Fence> create(const Context& ctx, bool signaled = false);
  static Fence wrap(VkDevice device, VkFence fence, Ownership ownership = Ownership::Borrowed);


  VkFence release() { return fence_.release(); }
  explicit operator bool() const { return static_cast<bool>(fence_); }
  VkFence handle() const { return fence_.handle(); }

  // Ok once signaled; a Timeout error naming the setting when it expires (the device is then marked so that
  // objects are freed only after the work ends), DeviceLost on loss.
  Status wait(std::chrono::nanoseconds timeout = std::chrono::seconds(600)) const;
  Result<bool> signaled() const;
  Status reset();

 private:
  DeviceObject<VkFence, &vkDestroyFence> fence_;
};

// vkBeginCommandBuffer with ONE_TIME_SUBMIT / vkEndCommandBuffer.
Status begin(VkCommandBuffer cmd);
Status end(VkCommandBuffer cmd);
// Submits one command buffer to the context's queue; `fence` (may be VK_NULL_HANDLE) signals at the end.
Status submit(const Context& ctx, VkCommandBuffer cmd, VkFence fence);

// Compute writes -> later compute reads/writes (a dependency between two dispatches).
void compute_barrier(VkCommandBuffer cmd);
// Every write -> every later access, host included. Heavy-handed, always correct.
void full_barrier(VkCommandBuffer cmd);

}  // namespace sonovox::gpu
