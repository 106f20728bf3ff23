#pragma once
// ShaderModule and ComputePipeline, made from SPIR-V embedded at build time (sonovox_add_shaders):
//
//   #include "sonovox/shaders/test_saxpy_comp.h"   // const uint32_t kTestSaxpyCompSpv[]
//   auto pipe = ComputePipeline::create(ctx, {.spirv = kTestSaxpyCompSpv,
//                                             .storage_buffer_count = 3,
//                                             .push_constant_size = sizeof(shader::TestSaxpyPush),
//                                             .specialization = {64}});   // constant_id 0 = local size
//
// Layout convention: descriptor set 0 holds `storage_buffer_count` storage buffers at bindings
// 0..N-1 (compute stage); one push-constant range [0, push_constant_size) for the compute stage.
#include <cstdint>
#include <span>
#include <vector>

#include <vulkan/vulkan.h>

#include "sonovox/gpu/device_object.h"
#include "sonovox/gpu/ownership.h"
#include "sonovox/result.h"

namespace sonovox::gpu {

class Context;

class ShaderModule {
 public:
  // `spirv` is the words of a SPIR-V module (checked for the magic number).
  static Result<ShaderModule> create(const Context& ctx, std::span<const uint32_t> spirv,
                                     const char* debug_name = nullptr);
  static ShaderModule wrap(VkDevice device, VkShaderModule module,
                           Ownership ownership = Ownership::Borrowed);


  VkShaderModule release() { return module_.release(); }
  explicit operator bool() const { return static_cast<bool>(module_); }
  VkShaderModule handle() const { return module_.handle(); }

 private:
  DeviceObject<VkShaderModule, &vkDestroyShaderModule> module_;
};

struct ComputePipelineDesc {
  std::span<const uint32_t> spirv;
  const char* entry_point = "main";
  uint32_t storage_buffer_count = 0;  // bindings 0..N-1 of set 0
  uint32_t push_constant_size = 0;    // bytes, multiple of 4, <= limits().max_push_constants_size
  // Value i goes to `layout(constant_id = i)` (uint). By convention constant 0 is local_size_x
  // (kSpecLocalSizeX in sonovox_shared.h).
  std::vector<uint32_t> specialization;
  const char* debug_name = nullptr;
};

class ComputePipeline {
 public:
  static Result<ComputePipeline> create(const Context& ctx, const ComputePipelineDesc& desc);
  static ComputePipeline wrap(VkDevice device, VkPipeline pipeline, VkPipelineLayout layout,
                              VkDescriptorSetLayout set_layout, uint32_t storage_buffer_count,
                              uint32_t push_constant_size, Ownership ownership = Ownership::Borrowed);


  struct Released {
    VkPipeline pipeline;
    VkPipelineLayout layout;
    VkDescriptorSetLayout set_layout;
  };
  Released release();  // the caller destroys the handles; this becomes empty

  explicit operator bool() const { return s_->pipeline != VK_NULL_HANDLE; }
  VkPipeline handle() const { return s_->pipeline; }
  VkPipelineLayout layout() const { return s_->layout; }
  VkDescriptorSetLayout set_layout() const { return s_->set_layout; }
  uint32_t storage_buffer_count() const { return s_->storage_buffer_count; }
  uint32_t push_constant_size() const { return s_->push_constant_size; }

  // Command-buffer helpers: bind the pipeline, bind a set at index 0, write push constants.
  void bind(VkCommandBuffer cmd) const;
  void bind_set(VkCommandBuffer cmd, VkDescriptorSet set) const;
  // Precondition: offset and size multiples of 4, offset + size <= push_constant_size().
  void push_constants(VkCommandBuffer cmd, const void* data, uint32_t size, uint32_t offset = 0) const;
  template <class T>
  void push(VkCommandBuffer cmd, const T& value, uint32_t offset = 0) const {
    push_constants(cmd, &value, static_cast<uint32_t>(sizeof(T)), offset);
  }

 private:
  struct State {
    DeviceRef device;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    uint32_t storage_buffer_count = 0;
    uint32_t push_constant_size = 0;
    Ownership ownership = Ownership::Owned;
    void destroy() const;
  };
  Unique<State> s_;
};

}  // namespace sonovox::gpu
