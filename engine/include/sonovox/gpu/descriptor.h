#pragma once
// DescriptorPool and the storage-buffer binding helper.
//
//   auto pool = DescriptorPool::create(ctx, {.max_sets = 4, .max_storage_buffers = 16});
//   auto set = pool->allocate_storage_set(ctx, pipe, {{0, &a}, {1, &b}, {2, &out}});
//
// Binding a range larger than limits().max_storage_buffer_range (lavapipe: 128 MiB) is refused with
// an InvalidArgument error naming the binding, the range and the limit; split such data over bindings.
#include <cstdint>
#include <initializer_list>
#include <span>

#include <vulkan/vulkan.h>

#include "sonovox/gpu/device_object.h"
#include "sonovox/gpu/ownership.h"
#include "sonovox/result.h"

namespace sonovox::gpu {

class Buffer;
class ComputePipeline;
class Context;

// One storage-buffer binding: `range` bytes of `buffer` from `offset` (VK_WHOLE_SIZE: to the end).
struct StorageBinding {
  uint32_t binding = 0;
  const Buffer* buffer = nullptr;
  VkDeviceSize offset = 0;
  VkDeviceSize range = VK_WHOLE_SIZE;
};

// Ok when `range` bytes fit one storage-buffer binding on this device; `what` names it in the error.
Status check_storage_buffer_range(const Context& ctx, VkDeviceSize range, const char* what = "binding");
// Also checks the buffer exists, has STORAGE usage, offset alignment and offset + range <= size.
Status check_storage_binding(const Context& ctx, const StorageBinding& binding);

// Writes storage-buffer descriptors into `set` after checking every binding (nothing is written when
// one fails).
Status write_storage_buffers(const Context& ctx, VkDescriptorSet set, std::span<const StorageBinding> bindings);
inline Status write_storage_buffers(const Context& ctx, VkDescriptorSet set,
                                    std::initializer_list<StorageBinding> bindings) {
  return write_storage_buffers(ctx, set, std::span<const StorageBinding>(bindings.begin(), bindings.size()));
}

struct DescriptorPoolDesc {
  uint32_t max_sets = 16;
  uint32_t max_storage_buffers = 64;  // descriptors across all sets
  const char* debug_name = nullptr;
};

class DescriptorPool {
 public:
  static Result<DescriptorPool> create(const Context& ctx, const DescriptorPoolDesc& desc = {});
  static DescriptorPool wrap(VkDevice device, VkDescriptorPool pool, Ownership ownership = Ownership::Borrowed);


  // Move-only (device_object.h); destruction frees every set allocated from it.
  VkDescriptorPool release() { return pool_.release(); }
  explicit operator bool() const { return static_cast<bool>(pool_); }
  VkDescriptorPool handle() const { return pool_.handle(); }

  // A set of `layout`; OutOfMemory when the pool is exhausted.
  Result<VkDescriptorSet> allocate(VkDescriptorSetLayout layout);
  // allocate(pipeline.set_layout()) + write_storage_buffers(); every binding of the pipeline must be given.
  Result<VkDescriptorSet> allocate_storage_set(const Context& ctx, const ComputePipeline& pipeline,
                                               std::span<const StorageBinding> bindings);
  Result<VkDescriptorSet> allocate_storage_set(const Context& ctx, const ComputePipeline& pipeline,
                                               std::initializer_list<StorageBinding> bindings) {
    return allocate_storage_set(ctx, pipeline, std::span<const StorageBinding>(bindings.begin(), bindings.size()));
  }
  // Returns every set to the pool (their handles become invalid). Only when the GPU no longer uses them.
  Status reset();

 private:
  DeviceObject<VkDescriptorPool, &vkDestroyDescriptorPool> pool_;
};

}  // namespace sonovox::gpu
