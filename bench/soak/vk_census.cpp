// Vulkan object census for the soak: this executable defines the create/destroy entry points it counts,
// so the engine's calls (static libraries linked into it) land here first; each forwards to the system
// loader's function (dlsym RTLD_NEXT) and keeps a live count per object type. No engine change needed.
#include "vk_census.h"

#include <dlfcn.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <unordered_map>

namespace {

std::array<std::atomic<int64_t>, size_t(soak::VkKind::Count)> g_live{};
std::array<std::atomic<int64_t>, size_t(soak::VkKind::Count)> g_created{};

template <class Fn>
Fn next(const char* name) {
  void* p = dlsym(RTLD_NEXT, name);
  if (!p) {
    std::fprintf(stderr, "soak: dlsym(RTLD_NEXT, %s) failed\n", name);
    std::abort();
  }
  return reinterpret_cast<Fn>(p);
}

void born(soak::VkKind k, int64_t n = 1) {
  g_live[size_t(k)] += n;
  g_created[size_t(k)] += n;
}
void died(soak::VkKind k, int64_t n = 1) { g_live[size_t(k)] -= n; }

}  // namespace

namespace soak {

const char* vk_kind_name(VkKind k) {
  static const char* names[] = {"buffer", "device_memory", "image", "image_view", "sampler", "shader_module",
                                "pipeline", "pipeline_layout", "descriptor_set_layout", "descriptor_pool",
                                "command_pool", "command_buffer", "fence", "semaphore", "query_pool",
                                "framebuffer", "render_pass"};
  return names[size_t(k)];
}
int64_t vk_live(VkKind k) { return g_live[size_t(k)].load(); }
int64_t vk_created(VkKind k) { return g_created[size_t(k)].load(); }

}  // namespace soak

using soak::VkKind;

// Create/destroy pairs with the same shape: (device, info, allocator, out) and (device, handle, allocator).
#define SOAK_PAIR(Kind, Name, Info, Handle)                                                                  \
  extern "C" VKAPI_ATTR VkResult VKAPI_CALL vkCreate##Name(VkDevice d, const Info* i,                      \
                                                           const VkAllocationCallbacks* a, Handle* out) {  \
    static auto real = next<PFN_vkCreate##Name>("vkCreate" #Name);                                           \
    const VkResult r = real(d, i, a, out);                                                                   \
    if (r == VK_SUCCESS) born(VkKind::Kind);                                                                 \
    return r;                                                                                                \
  }                                                                                                          \
  extern "C" VKAPI_ATTR void VKAPI_CALL vkDestroy##Name(VkDevice d, Handle h, const VkAllocationCallbacks* a) { \
    static auto real = next<PFN_vkDestroy##Name>("vkDestroy" #Name);                                         \
    if (h != VK_NULL_HANDLE) died(VkKind::Kind);                                                             \
    real(d, h, a);                                                                                           \
  }

SOAK_PAIR(Buffer, Buffer, VkBufferCreateInfo, VkBuffer)
SOAK_PAIR(Image, Image, VkImageCreateInfo, VkImage)
SOAK_PAIR(ImageView, ImageView, VkImageViewCreateInfo, VkImageView)
SOAK_PAIR(Sampler, Sampler, VkSamplerCreateInfo, VkSampler)
SOAK_PAIR(ShaderModule, ShaderModule, VkShaderModuleCreateInfo, VkShaderModule)
SOAK_PAIR(PipelineLayout, PipelineLayout, VkPipelineLayoutCreateInfo, VkPipelineLayout)
SOAK_PAIR(DescriptorSetLayout, DescriptorSetLayout, VkDescriptorSetLayoutCreateInfo, VkDescriptorSetLayout)
SOAK_PAIR(DescriptorPool, DescriptorPool, VkDescriptorPoolCreateInfo, VkDescriptorPool)
SOAK_PAIR(Fence, Fence, VkFenceCreateInfo, VkFence)
SOAK_PAIR(Semaphore, Semaphore, VkSemaphoreCreateInfo, VkSemaphore)
SOAK_PAIR(QueryPool, QueryPool, VkQueryPoolCreateInfo, VkQueryPool)
SOAK_PAIR(Framebuffer, Framebuffer, VkFramebufferCreateInfo, VkFramebuffer)
SOAK_PAIR(RenderPass, RenderPass, VkRenderPassCreateInfo, VkRenderPass)

extern "C" VKAPI_ATTR VkResult VKAPI_CALL vkAllocateMemory(VkDevice d, const VkMemoryAllocateInfo* i,
                                                           const VkAllocationCallbacks* a, VkDeviceMemory* out) {
  static auto real = next<PFN_vkAllocateMemory>("vkAllocateMemory");
  const VkResult r = real(d, i, a, out);
  if (r == VK_SUCCESS) born(VkKind::DeviceMemory);
  return r;
}
extern "C" VKAPI_ATTR void VKAPI_CALL vkFreeMemory(VkDevice d, VkDeviceMemory m, const VkAllocationCallbacks* a) {
  static auto real = next<PFN_vkFreeMemory>("vkFreeMemory");
  if (m != VK_NULL_HANDLE) died(VkKind::DeviceMemory);
  real(d, m, a);
}

extern "C" VKAPI_ATTR VkResult VKAPI_CALL vkCreateComputePipelines(VkDevice d, VkPipelineCache c, uint32_t n,
                                                                   const VkComputePipelineCreateInfo* i,
                                                                   const VkAllocationCallbacks* a, VkPipeline* out) {
  static auto real = next<PFN_vkCreateComputePipelines>("vkCreateComputePipelines");
  const VkResult r = real(d, c, n, i, a, out);
  if (r == VK_SUCCESS) born(VkKind::Pipeline, n);
  return r;
}
extern "C" VKAPI_ATTR VkResult VKAPI_CALL vkCreateGraphicsPipelines(VkDevice d, VkPipelineCache c, uint32_t n,
                                                                    const VkGraphicsPipelineCreateInfo* i,
                                                                    const VkAllocationCallbacks* a, VkPipeline* out) {
  static auto real = next<PFN_vkCreateGraphicsPipelines>("vkCreateGraphicsPipelines");
  const VkResult r = real(d, c, n, i, a, out);
  if (r == VK_SUCCESS) born(VkKind::Pipeline, n);
  return r;
}
extern "C" VKAPI_ATTR void VKAPI_CALL vkDestroyPipeline(VkDevice d, VkPipeline p, const VkAllocationCallbacks* a) {
  static auto real = next<PFN_vkDestroyPipeline>("vkDestroyPipeline");
  if (p != VK_NULL_HANDLE) died(VkKind::Pipeline);
  real(d, p, a);
}

// Command buffers die with their pool too: count them per pool.
namespace {
std::mutex g_pool_mutex;
std::unordered_map<VkCommandPool, int64_t> g_pool_buffers;
}  // namespace

extern "C" VKAPI_ATTR VkResult VKAPI_CALL vkCreateCommandPool(VkDevice d, const VkCommandPoolCreateInfo* i,
                                                              const VkAllocationCallbacks* a, VkCommandPool* out) {
  static auto real = next<PFN_vkCreateCommandPool>("vkCreateCommandPool");
  const VkResult r = real(d, i, a, out);
  if (r == VK_SUCCESS) born(VkKind::CommandPool);
  return r;
}
extern "C" VKAPI_ATTR void VKAPI_CALL vkDestroyCommandPool(VkDevice d, VkCommandPool p, const VkAllocationCallbacks* a) {
  static auto real = next<PFN_vkDestroyCommandPool>("vkDestroyCommandPool");
  if (p != VK_NULL_HANDLE) {
    died(VkKind::CommandPool);
    std::lock_guard lock(g_pool_mutex);
    auto it = g_pool_buffers.find(p);
    if (it != g_pool_buffers.end()) {
      died(VkKind::CommandBuffer, it->second);
      g_pool_buffers.erase(it);
    }
  }
  real(d, p, a);
}
extern "C" VKAPI_ATTR VkResult VKAPI_CALL vkAllocateCommandBuffers(VkDevice d, const VkCommandBufferAllocateInfo* i,
                                                                   VkCommandBuffer* out) {
  static auto real = next<PFN_vkAllocateCommandBuffers>("vkAllocateCommandBuffers");
  const VkResult r = real(d, i, out);
  if (r == VK_SUCCESS) {
    born(VkKind::CommandBuffer, i->commandBufferCount);
    std::lock_guard lock(g_pool_mutex);
    g_pool_buffers[i->commandPool] += i->commandBufferCount;
  }
  return r;
}
extern "C" VKAPI_ATTR void VKAPI_CALL vkFreeCommandBuffers(VkDevice d, VkCommandPool p, uint32_t n,
                                                           const VkCommandBuffer* bufs) {
  static auto real = next<PFN_vkFreeCommandBuffers>("vkFreeCommandBuffers");
  int64_t freed = 0;
  for (uint32_t k = 0; k < n; ++k) freed += bufs[k] != VK_NULL_HANDLE;
  died(VkKind::CommandBuffer, freed);
  {
    std::lock_guard lock(g_pool_mutex);
    g_pool_buffers[p] -= freed;
  }
  real(d, p, n, bufs);
}
