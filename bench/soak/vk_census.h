#pragma once
// Live Vulkan object counts of this process (see vk_census.cpp).
#include <cstdint>

#include <vulkan/vulkan.h>

namespace soak {

enum class VkKind {
  Buffer, DeviceMemory, Image, ImageView, Sampler, ShaderModule, Pipeline, PipelineLayout, DescriptorSetLayout,
  DescriptorPool, CommandPool, CommandBuffer, Fence, Semaphore, QueryPool, Framebuffer, RenderPass, Count
};
const char* vk_kind_name(VkKind k);
int64_t vk_live(VkKind k);     // created minus destroyed so far
int64_t vk_created(VkKind k);  // created so far

}  // namespace soak
