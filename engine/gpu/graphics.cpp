// Graphics-side wrappers: render passes, framebuffers, samplers, descriptors, pipelines, attachments.
#include "sonovox/gpu/graphics.h"
#include "sonovox/gpu/fault.h"

#include <array>
#include <string>

#include "sonovox/gpu/context.h"
#include "sonovox/gpu/pipeline.h"
#include "vk_util.h"

namespace sonovox::gpu {

VkSampleCountFlagBits supported_sample_count(const Context& ctx, VkSampleCountFlagBits wanted) {
  VkPhysicalDeviceProperties props{};
  vkGetPhysicalDeviceProperties(ctx.physical_device(), &props);
  const VkSampleCountFlags counts =
      props.limits.framebufferColorSampleCounts & props.limits.framebufferDepthSampleCounts;
  for (uint32_t s = wanted; s > 1; s >>= 1) {
    if ((counts & s) != 0) return static_cast<VkSampleCountFlagBits>(s);
  }
  return VK_SAMPLE_COUNT_1_BIT;
}

Result<VkFormat> choose_depth_format(const Context& ctx) {
  for (VkFormat f : {VK_FORMAT_D32_SFLOAT, VK_FORMAT_D24_UNORM_S8_UINT, VK_FORMAT_D16_UNORM}) {
    VkFormatProperties props{};
    vkGetPhysicalDeviceFormatProperties(ctx.physical_device(), f, &props);
    if ((props.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT) != 0) return f;
  }
  return fail(ErrorCode::Unsupported, "'", ctx.info().name,
              "' has no depth attachment format among D32_SFLOAT, D24_UNORM_S8_UINT, D16_UNORM");
}

Result<Image> create_attachment_image(const Context& ctx, const AttachmentDesc& desc) {
  const std::string what = std::string(desc.debug_name ? desc.debug_name : "attachment") + " " +
                           std::to_string(desc.width) + "x" + std::to_string(desc.height) + " x" +
                           std::to_string(int(desc.samples));
  if (desc.width == 0 || desc.height == 0) {
    return fail(ErrorCode::InvalidArgument, "create_attachment_image: empty image (", what, ")");
  }
  VkImageUsageFlags usage = desc.usage;
  if (desc.samples == VK_SAMPLE_COUNT_1_BIT) usage |= VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  VkImageFormatProperties fmt{};
  const VkResult supported = vkGetPhysicalDeviceImageFormatProperties(
      ctx.physical_device(), desc.format, VK_IMAGE_TYPE_2D, VK_IMAGE_TILING_OPTIMAL, usage, 0, &fmt);
  if (supported != VK_SUCCESS || (fmt.sampleCounts & desc.samples) == 0 || desc.width > fmt.maxExtent.width ||
      desc.height > fmt.maxExtent.height) {
    return fail(ErrorCode::Unsupported, "create_attachment_image: '", ctx.info().name, "' cannot make ", what,
                " of format ", int(desc.format), " (", vk_result_name(supported), ")");
  }
  const VkDevice device = ctx.device();
  VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  info.imageType = VK_IMAGE_TYPE_2D;
  info.format = desc.format;
  info.extent = {desc.width, desc.height, 1};
  info.mipLevels = 1;
  info.arrayLayers = 1;
  info.samples = desc.samples;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImage image = VK_NULL_HANDLE;
  SVX_VK_TRY(vkCreateImage(device, &info, nullptr, &image), "vkCreateImage (" + what + ")");
  // Owned from here on: every early return below frees what exists.
  ImageDesc idesc{.width = desc.width, .height = desc.height, .format = desc.format, .usage = usage,
                  .mip_levels = 1, .debug_name = desc.debug_name};
  Image owned = Image::wrap(device, image, VK_NULL_HANDLE, VK_NULL_HANDLE, idesc, Ownership::Owned);
  VkMemoryRequirements req{};
  vkGetImageMemoryRequirements(device, image, &req);
  uint32_t type = find_memory_type(ctx.memory_properties(), req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0);
  if (type == UINT32_MAX) type = find_memory_type(ctx.memory_properties(), req.memoryTypeBits, 0, 0);
  if (type == UINT32_MAX) return fail(ErrorCode::Unsupported, "create_attachment_image: no memory type for ", what);
  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = type;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  SVX_VK_TRY(allocate_memory(device, &alloc, &memory, what.c_str()), "vkAllocateMemory (" + what + ")");
  owned.release();
  owned = Image::wrap(device, image, VK_NULL_HANDLE, memory, idesc, Ownership::Owned);
  SVX_VK_TRY(vkBindImageMemory(device, image, memory, 0), "vkBindImageMemory (" + what + ")");
  VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  view.image = image;
  view.viewType = VK_IMAGE_VIEW_TYPE_2D;
  view.format = desc.format;
  view.subresourceRange = {aspect_of(desc.format), 0, 1, 0, 1};
  VkImageView image_view = VK_NULL_HANDLE;
  SVX_VK_TRY(vkCreateImageView(device, &view, nullptr, &image_view), "vkCreateImageView (" + what + ")");
  owned.release();
  ctx.set_debug_name(VK_OBJECT_TYPE_IMAGE, reinterpret_cast<uint64_t>(image), desc.debug_name);
  return Image::wrap(device, image, image_view, memory, idesc, Ownership::Owned);
}

namespace {

// One attachment; the stencil is loaded like the depth and never stored.
VkAttachmentDescription attachment(VkFormat format, VkSampleCountFlagBits samples, VkAttachmentLoadOp load,
                                   VkAttachmentStoreOp store, VkImageLayout initial, VkImageLayout final_layout) {
  VkAttachmentDescription a{};
  a.format = format;
  a.samples = samples;
  a.loadOp = load;
  a.storeOp = store;
  a.stencilLoadOp = load == VK_ATTACHMENT_LOAD_OP_CLEAR ? load : VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  a.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  a.initialLayout = initial;
  a.finalLayout = final_layout;
  return a;
}

}  // namespace

Result<RenderPass> create_render_pass(const Context& ctx, const RenderPassDesc& desc) {
  const bool msaa = desc.samples != VK_SAMPLE_COUNT_1_BIT;
  const bool depth = desc.depth_format != VK_FORMAT_UNDEFINED;
  std::vector<VkAttachmentDescription> atts;
  VkAttachmentDescription color = attachment(
      desc.color_format, desc.samples, desc.clear_color ? VK_ATTACHMENT_LOAD_OP_CLEAR : VK_ATTACHMENT_LOAD_OP_LOAD,
      msaa ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE,
      msaa || desc.clear_color ? VK_IMAGE_LAYOUT_UNDEFINED : desc.initial_layout,
      msaa ? VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL : desc.final_layout);
  color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;  // a colour format has no stencil
  if (msaa && !desc.clear_color) {
    return fail(ErrorCode::InvalidArgument, "create_render_pass: a multisampled pass must clear its colour");
  }
  atts.push_back(color);
  VkAttachmentReference color_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  if (depth) {
    atts.push_back(attachment(desc.depth_format, desc.samples, VK_ATTACHMENT_LOAD_OP_CLEAR,
                              VK_ATTACHMENT_STORE_OP_DONT_CARE, VK_IMAGE_LAYOUT_UNDEFINED,
                              VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL));
  }
  VkAttachmentReference resolve_ref{uint32_t(atts.size()), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  if (msaa) {
    atts.push_back(attachment(desc.color_format, VK_SAMPLE_COUNT_1_BIT, VK_ATTACHMENT_LOAD_OP_DONT_CARE,
                              VK_ATTACHMENT_STORE_OP_STORE, VK_IMAGE_LAYOUT_UNDEFINED, desc.final_layout));
  }
  VkSubpassDescription sub{};
  sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  sub.colorAttachmentCount = 1;
  sub.pColorAttachments = &color_ref;
  sub.pDepthStencilAttachment = depth ? &depth_ref : nullptr;
  sub.pResolveAttachments = msaa ? &resolve_ref : nullptr;
  // Earlier transfers/draws/presentation into the target -> this pass; this pass -> later copies/draws.
  std::array<VkSubpassDependency, 2> deps{};
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 0;
  deps[0].srcStageMask = VK_PIPELINE_STAGE_ALL_COMMANDS_BIT;
  deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                         VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
  deps[0].srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
  deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_COLOR_ATTACHMENT_READ_BIT |
                          VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT |
                          VK_ACCESS_SHADER_READ_BIT;
  deps[1].srcSubpass = 0;
  deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[1].dstStageMask = VK_PIPELINE_STAGE_ALL_COMMANDS_BIT;
  deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  VkRenderPassCreateInfo info{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  info.attachmentCount = uint32_t(atts.size());
  info.pAttachments = atts.data();
  info.subpassCount = 1;
  info.pSubpasses = &sub;
  info.dependencyCount = uint32_t(deps.size());
  info.pDependencies = deps.data();
  VkRenderPass pass = VK_NULL_HANDLE;
  SVX_VK_TRY(vkCreateRenderPass(ctx.device(), &info, nullptr, &pass), "vkCreateRenderPass");
  return RenderPass::wrap(ctx.device(), pass, Ownership::Owned);
}

Result<Framebuffer> create_framebuffer(const Context& ctx, VkRenderPass pass, std::span<const VkImageView> attachments,
                                       uint32_t width, uint32_t height) {
  VkFramebufferCreateInfo info{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  info.renderPass = pass;
  info.attachmentCount = uint32_t(attachments.size());
  info.pAttachments = attachments.data();
  info.width = width;
  info.height = height;
  info.layers = 1;
  VkFramebuffer fb = VK_NULL_HANDLE;
  SVX_VK_TRY(vkCreateFramebuffer(ctx.device(), &info, nullptr, &fb),
             "vkCreateFramebuffer (" + std::to_string(width) + "x" + std::to_string(height) + ")");
  return Framebuffer::wrap(ctx.device(), fb, Ownership::Owned);
}

Result<Sampler> create_sampler(const Context& ctx, const SamplerDesc& desc) {
  VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  info.magFilter = desc.filter;
  info.minFilter = desc.filter;
  info.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  info.addressModeU = info.addressModeV = info.addressModeW = desc.address;
  info.maxLod = 0.0f;
  info.borderColor = VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK;
  VkSampler s = VK_NULL_HANDLE;
  SVX_VK_TRY(vkCreateSampler(ctx.device(), &info, nullptr, &s), "vkCreateSampler");
  return Sampler::wrap(ctx.device(), s, Ownership::Owned);
}

Result<DescriptorSetLayout> create_descriptor_set_layout(const Context& ctx,
                                                         std::span<const VkDescriptorSetLayoutBinding> bindings) {
  VkDescriptorSetLayoutCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  info.bindingCount = uint32_t(bindings.size());
  info.pBindings = bindings.data();
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  SVX_VK_TRY(vkCreateDescriptorSetLayout(ctx.device(), &info, nullptr, &layout), "vkCreateDescriptorSetLayout");
  return DescriptorSetLayout::wrap(ctx.device(), layout, Ownership::Owned);
}

Result<GraphicsDescriptorPool> create_graphics_descriptor_pool(const Context& ctx, uint32_t max_sets,
                                                               std::span<const VkDescriptorPoolSize> sizes) {
  VkDescriptorPoolCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  info.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  info.maxSets = max_sets;
  info.poolSizeCount = uint32_t(sizes.size());
  info.pPoolSizes = sizes.data();
  VkDescriptorPool pool = VK_NULL_HANDLE;
  SVX_VK_TRY(vkCreateDescriptorPool(ctx.device(), &info, nullptr, &pool), "vkCreateDescriptorPool");
  return GraphicsDescriptorPool::wrap(ctx.device(), pool, Ownership::Owned);
}

Result<VkDescriptorSet> allocate_descriptor_set(const Context& ctx, VkDescriptorPool pool, VkDescriptorSetLayout layout) {
  VkDescriptorSetAllocateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  info.descriptorPool = pool;
  info.descriptorSetCount = 1;
  info.pSetLayouts = &layout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  const VkResult r = vkAllocateDescriptorSets(ctx.device(), &info, &set);
  if (r != VK_SUCCESS) {
    return fail(ErrorCode::OutOfMemory, "vkAllocateDescriptorSets: the descriptor pool is exhausted (",
                vk_result_name(r), ")");
  }
  return set;
}

Result<Semaphore> create_semaphore(const Context& ctx) {
  VkSemaphoreCreateInfo info{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  VkSemaphore s = VK_NULL_HANDLE;
  SVX_VK_TRY(vkCreateSemaphore(ctx.device(), &info, nullptr, &s), "vkCreateSemaphore");
  return Semaphore::wrap(ctx.device(), s, Ownership::Owned);
}

Result<GraphicsPipeline> create_graphics_pipeline(const Context& ctx, const GraphicsPipelineDesc& desc) {
  const char* name = desc.debug_name ? desc.debug_name : "graphics pipeline";
  if (desc.render_pass == VK_NULL_HANDLE) {
    return fail(ErrorCode::InvalidArgument, "create_graphics_pipeline(", name, "): no render pass");
  }
  if (desc.push_constant_size % 4 != 0 || desc.push_constant_size > ctx.limits().max_push_constants_size) {
    return fail(ErrorCode::InvalidArgument, "create_graphics_pipeline(", name, "): push constants of ",
                desc.push_constant_size, " bytes (multiple of 4, at most ", ctx.limits().max_push_constants_size, ")");
  }
  auto vs = ShaderModule::create(ctx, desc.vertex_spirv, name);
  if (!vs) return vs.error();
  auto fs = ShaderModule::create(ctx, desc.fragment_spirv, name);
  if (!fs) return fs.error();

  GraphicsPipeline out;
  out.push_constant_size = desc.push_constant_size;
  VkPushConstantRange range{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, desc.push_constant_size};
  VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layout_info.setLayoutCount = uint32_t(desc.set_layouts.size());
  layout_info.pSetLayouts = desc.set_layouts.data();
  layout_info.pushConstantRangeCount = desc.push_constant_size > 0 ? 1 : 0;
  layout_info.pPushConstantRanges = &range;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  SVX_VK_TRY(vkCreatePipelineLayout(ctx.device(), &layout_info, nullptr, &layout), "vkCreatePipelineLayout");
  out.layout = PipelineLayout::wrap(ctx.device(), layout, Ownership::Owned);

  std::array<VkPipelineShaderStageCreateInfo, 2> stages{};
  stages[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT,
               vs->handle(), "main", nullptr};
  stages[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT,
               fs->handle(), "main", nullptr};
  VkPipelineVertexInputStateCreateInfo vertex_input{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  assembly.topology = desc.topology;
  VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  viewport.viewportCount = 1;
  viewport.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  raster.polygonMode = VK_POLYGON_MODE_FILL;
  raster.cullMode = desc.cull;
  raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  raster.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = desc.samples;
  VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  depth.depthTestEnable = desc.depth_test ? VK_TRUE : VK_FALSE;
  depth.depthWriteEnable = desc.depth_write ? VK_TRUE : VK_FALSE;
  depth.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
  VkPipelineColorBlendAttachmentState blend{};
  blend.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT |
                         VK_COLOR_COMPONENT_A_BIT;
  if (desc.blend == BlendMode::Alpha) {
    blend.blendEnable = VK_TRUE;
    blend.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    blend.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    blend.colorBlendOp = VK_BLEND_OP_ADD;
    blend.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    blend.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    blend.alphaBlendOp = VK_BLEND_OP_ADD;
  }
  VkPipelineColorBlendStateCreateInfo blend_state{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  blend_state.attachmentCount = 1;
  blend_state.pAttachments = &blend;
  const std::array<VkDynamicState, 2> dyn{VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dynamic.dynamicStateCount = uint32_t(dyn.size());
  dynamic.pDynamicStates = dyn.data();

  VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  info.stageCount = uint32_t(stages.size());
  info.pStages = stages.data();
  info.pVertexInputState = &vertex_input;
  info.pInputAssemblyState = &assembly;
  info.pViewportState = &viewport;
  info.pRasterizationState = &raster;
  info.pMultisampleState = &ms;
  info.pDepthStencilState = &depth;
  info.pColorBlendState = &blend_state;
  info.pDynamicState = &dynamic;
  info.layout = layout;
  info.renderPass = desc.render_pass;
  info.subpass = desc.subpass;
  VkPipeline pipeline = VK_NULL_HANDLE;
  SVX_VK_TRY(vkCreateGraphicsPipelines(ctx.device(), VK_NULL_HANDLE, 1, &info, nullptr, &pipeline),
             std::string("vkCreateGraphicsPipelines (") + name + ")");
  out.pipeline = Pipeline::wrap(ctx.device(), pipeline, Ownership::Owned);
  ctx.set_debug_name(VK_OBJECT_TYPE_PIPELINE, reinterpret_cast<uint64_t>(pipeline), desc.debug_name);
  return out;
}

void GraphicsPipeline::bind(VkCommandBuffer cmd) const {
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline.handle());
}

void GraphicsPipeline::push_constants(VkCommandBuffer cmd, const void* data, uint32_t size) const {
  SVX_CHECK(size <= push_constant_size && size % 4 == 0, "GraphicsPipeline::push_constants: bad size");
  vkCmdPushConstants(cmd, layout.handle(), VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, size, data);
}

void set_viewport(VkCommandBuffer cmd, int32_t x, int32_t y, uint32_t width, uint32_t height) {
  const VkViewport vp{float(x), float(y), float(width), float(height), 0.0f, 1.0f};
  const VkRect2D sc{{x, y}, {width, height}};
  vkCmdSetViewport(cmd, 0, 1, &vp);
  vkCmdSetScissor(cmd, 0, 1, &sc);
}

void copy_buffer_to_image(VkCommandBuffer cmd, VkBuffer buffer, const Image& image) {
  VkBufferImageCopy region{};
  region.imageSubresource = {image.aspect(), 0, 0, 1};
  region.imageExtent = {image.extent().width, image.extent().height, 1};
  vkCmdCopyBufferToImage(cmd, buffer, image.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
}

void copy_image_to_buffer(VkCommandBuffer cmd, const Image& image, VkBuffer buffer) {
  VkBufferImageCopy region{};
  region.imageSubresource = {image.aspect(), 0, 0, 1};
  region.imageExtent = {image.extent().width, image.extent().height, 1};
  vkCmdCopyImageToBuffer(cmd, image.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer, 1, &region);
}

}  // namespace sonovox::gpu
