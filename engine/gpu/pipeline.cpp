// ShaderModule and ComputePipeline.
#include "sonovox/gpu/pipeline.h"

#include <string>
#include <utility>
#include <vector>

#include "sonovox/gpu/context.h"
#include "vk_util.h"

namespace sonovox::gpu {
namespace {

constexpr uint32_t kSpirvMagic = 0x07230203;

std::string name_or(const char* name, const char* fallback) {
  return std::string("'") + (name != nullptr ? name : fallback) + "'";
}

}  // namespace

// --- ShaderModule --------------------------------------------------------------------------------

Result<ShaderModule> ShaderModule::create(const Context& ctx, std::span<const uint32_t> spirv, const char* debug_name) {
  if (spirv.size() < 5 || spirv[0] != kSpirvMagic) {
    return fail(ErrorCode::InvalidArgument, "ShaderModule::create ", name_or(debug_name, "shader"), ": ",
                spirv.size(), " words that do not start with the SPIR-V magic number 0x07230203");
  }
  VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  info.codeSize = spirv.size_bytes();
  info.pCode = spirv.data();
  VkShaderModule module = VK_NULL_HANDLE;
  SVX_VK_TRY(vkCreateShaderModule(ctx.device(), &info, nullptr, &module),
             "vkCreateShaderModule " + name_or(debug_name, "shader"));
  ctx.set_debug_name(VK_OBJECT_TYPE_SHADER_MODULE, reinterpret_cast<uint64_t>(module), debug_name);
  return wrap(ctx.device(), module, Ownership::Owned);
}

ShaderModule ShaderModule::wrap(VkDevice device, VkShaderModule module, Ownership ownership) {
  ShaderModule m;
  m.module_ = decltype(m.module_)::wrap(device, module, ownership);
  return m;
}

// --- ComputePipeline -----------------------------------------------------------------------------

Result<ComputePipeline> ComputePipeline::create(const Context& ctx, const ComputePipelineDesc& desc) {
  const std::string name = name_or(desc.debug_name, "compute pipeline");
  const uint32_t max_push = ctx.limits().max_push_constants_size;
  if (desc.push_constant_size % 4 != 0 || desc.push_constant_size > max_push) {
    return fail(ErrorCode::InvalidArgument, "ComputePipeline::create ", name, ": push_constant_size ",
                desc.push_constant_size, " must be a multiple of 4 and at most maxPushConstantsSize (", max_push, ")");
  }
  const uint32_t max_buffers = ctx.limits().max_per_stage_storage_buffers;
  if (max_buffers && desc.storage_buffer_count > max_buffers) {
    return fail(ErrorCode::Unsupported, "ComputePipeline::create ", name, ": ", desc.storage_buffer_count,
                " storage buffers, above the device's maxPerStageDescriptorStorageBuffers (", max_buffers, ")");
  }
  Result<ShaderModule> module = ShaderModule::create(ctx, desc.spirv, desc.debug_name);
  if (!module) return module.error();

  const VkDevice device = ctx.device();
  ComputePipeline p;
  p.s_->device = device;
  p.s_->storage_buffer_count = desc.storage_buffer_count;
  p.s_->push_constant_size = desc.push_constant_size;

  std::vector<VkDescriptorSetLayoutBinding> bindings(desc.storage_buffer_count);
  for (uint32_t i = 0; i < desc.storage_buffer_count; ++i) {
    bindings[i] = {i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  }
  VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  set_info.bindingCount = desc.storage_buffer_count;
  set_info.pBindings = bindings.data();
  SVX_VK_TRY(vkCreateDescriptorSetLayout(device, &set_info, nullptr, &p.s_->set_layout),
             "vkCreateDescriptorSetLayout " + name);

  const VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, desc.push_constant_size};
  VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layout_info.setLayoutCount = 1;
  layout_info.pSetLayouts = &p.s_->set_layout;
  layout_info.pushConstantRangeCount = desc.push_constant_size > 0 ? 1 : 0;
  layout_info.pPushConstantRanges = &push;
  SVX_VK_TRY(vkCreatePipelineLayout(device, &layout_info, nullptr, &p.s_->layout), "vkCreatePipelineLayout " + name);

  std::vector<VkSpecializationMapEntry> entries(desc.specialization.size());
  for (uint32_t i = 0; i < entries.size(); ++i) {
    entries[i] = {i, static_cast<uint32_t>(i * sizeof(uint32_t)), sizeof(uint32_t)};
  }
  VkSpecializationInfo spec{};
  spec.mapEntryCount = static_cast<uint32_t>(entries.size());
  spec.pMapEntries = entries.data();
  spec.dataSize = desc.specialization.size() * sizeof(uint32_t);
  spec.pData = desc.specialization.data();

  VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = module->handle();
  info.stage.pName = desc.entry_point;
  info.stage.pSpecializationInfo = entries.empty() ? nullptr : &spec;
  info.layout = p.s_->layout;
  SVX_VK_TRY(vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &p.s_->pipeline),
             "vkCreateComputePipelines " + name);
  ctx.set_debug_name(VK_OBJECT_TYPE_PIPELINE, reinterpret_cast<uint64_t>(p.s_->pipeline), desc.debug_name);
  return p;  // the shader module is no longer needed once the pipeline exists
}

ComputePipeline ComputePipeline::wrap(VkDevice device, VkPipeline pipeline, VkPipelineLayout layout,
                                      VkDescriptorSetLayout set_layout, uint32_t storage_buffer_count,
                                      uint32_t push_constant_size, Ownership ownership) {
  ComputePipeline p;
  p.s_ = Unique<State>(State{device, pipeline, layout, set_layout, storage_buffer_count, push_constant_size, ownership});
  return p;
}

void ComputePipeline::State::destroy() const {
  if (pipeline != VK_NULL_HANDLE) vkDestroyPipeline(device, pipeline, nullptr);
  if (layout != VK_NULL_HANDLE) vkDestroyPipelineLayout(device, layout, nullptr);
  if (set_layout != VK_NULL_HANDLE) vkDestroyDescriptorSetLayout(device, set_layout, nullptr);
}

ComputePipeline::Released ComputePipeline::release() {
  const State s = s_.release();
  return {s.pipeline, s.layout, s.set_layout};
}

void ComputePipeline::bind(VkCommandBuffer cmd) const {
  SVX_CHECK(s_->pipeline != VK_NULL_HANDLE, "bind() on an empty ComputePipeline");
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, s_->pipeline);
}

void ComputePipeline::bind_set(VkCommandBuffer cmd, VkDescriptorSet set) const {
  SVX_CHECK(set != VK_NULL_HANDLE, "bind_set() with a null descriptor set");
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, s_->layout, 0, 1, &set, 0, nullptr);
}

void ComputePipeline::push_constants(VkCommandBuffer cmd, const void* data, uint32_t size, uint32_t offset) const {
  SVX_CHECK(size % 4 == 0 && offset % 4 == 0 && size > 0 && offset + size <= s_->push_constant_size,
            "push_constants(size ", size, ", offset ", offset, ") outside the pipeline's push range of ",
            s_->push_constant_size, " bytes (offset and size must be multiples of 4)");
  vkCmdPushConstants(cmd, s_->layout, VK_SHADER_STAGE_COMPUTE_BIT, offset, size, data);
}

}  // namespace sonovox::gpu
