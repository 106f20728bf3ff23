#pragma once
// Graphics-side RAII wrappers (render passes, framebuffers, samplers, descriptor layouts and pools,
// graphics pipelines, semaphores) and multisampled attachment images, for engine/render and the hosts.
//
//   auto pass = create_render_pass(ctx, {.color_format = VK_FORMAT_R8G8B8A8_UNORM,
//                                        .depth_format = VK_FORMAT_D32_SFLOAT, .samples = VK_SAMPLE_COUNT_4_BIT});
//   auto pipe = create_graphics_pipeline(ctx, {.vertex_spirv = kRenderMeshVertSpv, ..., .render_pass = pass->handle()});
//
// Every wrapper is a DeviceObject: move-only, destroys its handle unless borrowed (wrap(..., Borrowed)),
// release() gives the handle up. Like the rest of engine/gpu they hold a DeviceRef (device_ref.h), so the
// Context's device outlives them whatever the order. The classic VkRenderPass path is used (no dynamic rendering), so the Vulkan 1.2
// context works on every device without extra features.
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include <vulkan/vulkan.h>

#include "sonovox/gpu/image.h"
#include "sonovox/gpu/device_object.h"
#include "sonovox/gpu/ownership.h"
#include "sonovox/result.h"

namespace sonovox::gpu {

class Context;

using RenderPass = DeviceObject<VkRenderPass, &vkDestroyRenderPass>;
using Framebuffer = DeviceObject<VkFramebuffer, &vkDestroyFramebuffer>;
using Sampler = DeviceObject<VkSampler, &vkDestroySampler>;
using DescriptorSetLayout = DeviceObject<VkDescriptorSetLayout, &vkDestroyDescriptorSetLayout>;
using PipelineLayout = DeviceObject<VkPipelineLayout, &vkDestroyPipelineLayout>;
using Pipeline = DeviceObject<VkPipeline, &vkDestroyPipeline>;
using Semaphore = DeviceObject<VkSemaphore, &vkDestroySemaphore>;
using ImageView = DeviceObject<VkImageView, &vkDestroyImageView>;
// A descriptor pool for any descriptor type (gpu::DescriptorPool is the storage-buffer-only one).
using GraphicsDescriptorPool = DeviceObject<VkDescriptorPool, &vkDestroyDescriptorPool>;

// The largest sample count <= `wanted` that colour and depth attachments both support.
VkSampleCountFlagBits supported_sample_count(const Context& ctx, VkSampleCountFlagBits wanted);
// The first depth format of D32_SFLOAT, D24_UNORM_S8_UINT, D16_UNORM usable as an optimal-tiling attachment.
Result<VkFormat> choose_depth_format(const Context& ctx);

struct AttachmentDesc {
  uint32_t width = 0;
  uint32_t height = 0;
  VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
  VkImageUsageFlags usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
  VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
  const char* debug_name = nullptr;
};
// A device-local 2D image with a view, any sample count (gpu::Image::create makes single-sample ones).
Result<Image> create_attachment_image(const Context& ctx, const AttachmentDesc& desc);

struct RenderPassDesc {
  VkFormat color_format = VK_FORMAT_R8G8B8A8_UNORM;
  VkFormat depth_format = VK_FORMAT_UNDEFINED;   // UNDEFINED: no depth attachment
  VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;  // > 1: attachment 0 multisampled, resolved into
                                                           // a single-sample attachment (the last one)
  bool clear_color = true;                       // false: load the target's contents (overlay passes)
  VkImageLayout initial_layout = VK_IMAGE_LAYOUT_UNDEFINED;  // of the (resolved) target when loading
  VkImageLayout final_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;  // of the (resolved) target
};
// Attachments in framebuffer order: [color (multisampled or the target)], [depth], [resolve target].
Result<RenderPass> create_render_pass(const Context& ctx, const RenderPassDesc& desc);

Result<Framebuffer> create_framebuffer(const Context& ctx, VkRenderPass pass, std::span<const VkImageView> attachments,
                                       uint32_t width, uint32_t height);

struct SamplerDesc {
  VkFilter filter = VK_FILTER_LINEAR;
  VkSamplerAddressMode address = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
};
Result<Sampler> create_sampler(const Context& ctx, const SamplerDesc& desc = {});

Result<DescriptorSetLayout> create_descriptor_set_layout(const Context& ctx,
                                                         std::span<const VkDescriptorSetLayoutBinding> bindings);
Result<GraphicsDescriptorPool> create_graphics_descriptor_pool(const Context& ctx, uint32_t max_sets,
                                                               std::span<const VkDescriptorPoolSize> sizes);
// OutOfMemory when the pool is exhausted.
Result<VkDescriptorSet> allocate_descriptor_set(const Context& ctx, VkDescriptorPool pool, VkDescriptorSetLayout layout);

Result<Semaphore> create_semaphore(const Context& ctx);

enum class BlendMode { Opaque, Alpha };

struct GraphicsPipelineDesc {
  std::span<const uint32_t> vertex_spirv;
  std::span<const uint32_t> fragment_spirv;
  std::vector<VkDescriptorSetLayout> set_layouts;
  uint32_t push_constant_size = 0;       // one range, vertex | fragment stages
  VkPrimitiveTopology topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkCullModeFlags cull = VK_CULL_MODE_BACK_BIT;  // counter-clockwise front faces (in Vulkan's y-down clip space)
  bool depth_test = true;
  bool depth_write = true;
  BlendMode blend = BlendMode::Opaque;
  VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
  VkRenderPass render_pass = VK_NULL_HANDLE;
  uint32_t subpass = 0;
  const char* debug_name = nullptr;
};

// A pipeline and its layout; viewport and scissor are dynamic state. No vertex input: shaders pull
// vertices from storage buffers.
struct GraphicsPipeline {
  PipelineLayout layout;
  Pipeline pipeline;
  uint32_t push_constant_size = 0;
  void bind(VkCommandBuffer cmd) const;
  void push_constants(VkCommandBuffer cmd, const void* data, uint32_t size) const;
  template <class T>
  void push(VkCommandBuffer cmd, const T& value) const {
    push_constants(cmd, &value, static_cast<uint32_t>(sizeof(T)));
  }
};
Result<GraphicsPipeline> create_graphics_pipeline(const Context& ctx, const GraphicsPipelineDesc& desc);

// Viewport (y down, depth 0..1) and scissor covering the rectangle.
void set_viewport(VkCommandBuffer cmd, int32_t x, int32_t y, uint32_t width, uint32_t height);

// Records a buffer -> image copy of a whole single-mip image (the image must be in TRANSFER_DST_OPTIMAL).
void copy_buffer_to_image(VkCommandBuffer cmd, VkBuffer buffer, const Image& image);
// Records an image -> buffer copy of a whole single-mip image (the image must be in TRANSFER_SRC_OPTIMAL).
void copy_image_to_buffer(VkCommandBuffer cmd, const Image& image, VkBuffer buffer);

}  // namespace sonovox::gpu
