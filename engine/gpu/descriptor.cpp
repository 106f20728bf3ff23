// DescriptorPool and storage-buffer bindings, with the maxStorageBufferRange check.
#include "sonovox/gpu/descriptor.h"

#include <utility>
#include <vector>

#include "sonovox/gpu/buffer.h"
#include "sonovox/gpu/context.h"
#include "sonovox/gpu/pipeline.h"
#include "vk_util.h"

namespace sonovox::gpu {

Status check_storage_buffer_range(const Context& ctx, VkDeviceSize range, const char* what) {
  const uint64_t limit = ctx.limits().max_storage_buffer_range;
  if (range > limit) {
    return fail(ErrorCode::InvalidArgument, what, ": a storage-buffer binding of ", range, " bytes (",
                range / (1024.0 * 1024.0), " MiB) exceeds maxStorageBufferRange of '", ctx.info().name, "' (",
                limit, " bytes = ", limit / (1024.0 * 1024.0),
                " MiB); bind it in pieces (offset/range) or split the data over several bindings");
  }
  return ok_status();
}

Status check_storage_binding(const Context& ctx, const StorageBinding& b) {
  const std::string what = "storage binding " + std::to_string(b.binding);
  if (b.buffer == nullptr || !*b.buffer) return fail(ErrorCode::InvalidArgument, what, ": no buffer");
  if ((b.buffer->usage() & VK_BUFFER_USAGE_STORAGE_BUFFER_BIT) == 0) {
    return fail(ErrorCode::InvalidArgument, what, ": the buffer was created without STORAGE_BUFFER usage");
  }
  const VkDeviceSize size = b.buffer->size();
  if (b.offset >= size) {
    return fail(ErrorCode::InvalidArgument, what, ": offset ", b.offset, " is not inside the ", size, "-byte buffer");
  }
  const uint64_t align = ctx.limits().min_storage_buffer_offset_alignment;
  if (align > 1 && b.offset % align != 0) {
    return fail(ErrorCode::InvalidArgument, what, ": offset ", b.offset,
                " is not a multiple of minStorageBufferOffsetAlignment (", align, ")");
  }
  const VkDeviceSize range = b.range == VK_WHOLE_SIZE ? size - b.offset : b.range;
  if (range == 0 || b.offset + range > size) {
    return fail(ErrorCode::InvalidArgument, what, ": range [", b.offset, ", ", b.offset + range,
                ") does not lie inside the ", size, "-byte buffer");
  }
  return check_storage_buffer_range(ctx, range, what.c_str());
}

Status write_storage_buffers(const Context& ctx, VkDescriptorSet set, std::span<const StorageBinding> bindings) {
  SVX_CHECK(set != VK_NULL_HANDLE, "write_storage_buffers() into a null descriptor set");
  for (const StorageBinding& b : bindings) {
    if (Status s = check_storage_binding(ctx, b); !s) return s;
  }
  std::vector<VkDescriptorBufferInfo> infos(bindings.size());
  std::vector<VkWriteDescriptorSet> writes(bindings.size());
  for (size_t i = 0; i < bindings.size(); ++i) {
    infos[i] = {bindings[i].buffer->handle(), bindings[i].offset, bindings[i].range};
    writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[i].dstSet = set;
    writes[i].dstBinding = bindings[i].binding;
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    writes[i].pBufferInfo = &infos[i];
  }
  vkUpdateDescriptorSets(ctx.device(), static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
  return ok_status();
}

Result<DescriptorPool> DescriptorPool::create(const Context& ctx, const DescriptorPoolDesc& desc) {
  if (desc.max_sets == 0 || desc.max_storage_buffers == 0) {
    return fail(ErrorCode::InvalidArgument, "DescriptorPool::create: max_sets (", desc.max_sets,
                ") and max_storage_buffers (", desc.max_storage_buffers, ") must be > 0");
  }
  const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, desc.max_storage_buffers};
  VkDescriptorPoolCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  info.maxSets = desc.max_sets;
  info.poolSizeCount = 1;
  info.pPoolSizes = &size;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  SVX_VK_TRY(vkCreateDescriptorPool(ctx.device(), &info, nullptr, &pool), "vkCreateDescriptorPool");
  ctx.set_debug_name(VK_OBJECT_TYPE_DESCRIPTOR_POOL, reinterpret_cast<uint64_t>(pool), desc.debug_name);
  return wrap(ctx.device(), pool, Ownership::Owned);
}

DescriptorPool DescriptorPool::wrap(VkDevice device, VkDescriptorPool pool, Ownership ownership) {
  DescriptorPool p;
  p.pool_ = decltype(p.pool_)::wrap(device, pool, ownership);
  return p;
}

Result<VkDescriptorSet> DescriptorPool::allocate(VkDescriptorSetLayout layout) {
  SVX_CHECK(pool_, "allocate() on an empty DescriptorPool");
  VkDescriptorSetAllocateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  info.descriptorPool = pool_.handle();
  info.descriptorSetCount = 1;
  info.pSetLayouts = &layout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  const VkResult r = vkAllocateDescriptorSets(pool_.device(), &info, &set);
  if (r == VK_ERROR_OUT_OF_POOL_MEMORY || r == VK_ERROR_FRAGMENTED_POOL) {
    return fail(ErrorCode::OutOfMemory, "descriptor pool exhausted (", vk_result_name(r),
                "): create it with larger max_sets / max_storage_buffers, or reset() it");
  }
  SVX_VK_TRY(r, "vkAllocateDescriptorSets");
  return set;
}

Result<VkDescriptorSet> DescriptorPool::allocate_storage_set(const Context& ctx, const ComputePipeline& pipeline,
                                                             std::span<const StorageBinding> bindings) {
  std::vector<bool> seen(pipeline.storage_buffer_count(), false);
  for (const StorageBinding& b : bindings) {
    if (b.binding >= seen.size()) {
      return fail(ErrorCode::InvalidArgument, "storage binding ", b.binding, " does not exist: the pipeline has ",
                  seen.size(), " (0..", seen.size() == 0 ? 0 : seen.size() - 1, ")");
    }
    seen[b.binding] = true;
  }
  for (size_t i = 0; i < seen.size(); ++i) {
    if (!seen[i]) return fail(ErrorCode::InvalidArgument, "storage binding ", i, " of the pipeline was not given");
  }
  for (const StorageBinding& b : bindings) {  // before allocating, so a bad binding costs no set
    SVX_TRY(check_storage_binding(ctx, b));
  }
  Result<VkDescriptorSet> set = allocate(pipeline.set_layout());
  if (!set) return set;
  SVX_TRY(write_storage_buffers(ctx, *set, bindings));
  return set;
}

Status DescriptorPool::reset() {
  SVX_VK_TRY(vkResetDescriptorPool(pool_.device(), pool_.handle(), 0), "vkResetDescriptorPool");
  return ok_status();
}

}  // namespace sonovox::gpu
