// The borrowed-device seam: a host creates instance + device with raw Vulkan, sonovox runs on them,
// the Context goes away, the host's device still works, the host destroys it. The host's own
// messenger outlives the Context, so it also sees leaks at vkDestroyDevice.
#include <cstring>
#include <string>
#include <vector>

#include <catch2/catch_test_macros.hpp>

#include "gpu_test_util.h"
#include "sonovox/shaders/test_fill_comp.h"

namespace sg = sonovox::gpu;
namespace sh = sonovox::gpu::shader;

namespace {

struct HostLog {
  std::vector<std::string> messages;
};

VKAPI_ATTR VkBool32 VKAPI_CALL host_callback(VkDebugUtilsMessageSeverityFlagBitsEXT, VkDebugUtilsMessageTypeFlagsEXT,
                                             const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  static_cast<HostLog*>(user)->messages.emplace_back(data != nullptr && data->pMessage ? data->pMessage : "?");
  return VK_FALSE;
}

std::string joined(const HostLog& log) {
  std::string s = std::to_string(log.messages.size()) + " host validation message(s)";
  for (const auto& m : log.messages) s += "\n" + m;
  return s;
}

// What a host engine would do: its own instance (validation + debug utils), device and queue.
struct HostDevice {
  HostLog log;
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  uint32_t family = UINT32_MAX;
  VkQueue queue = VK_NULL_HANDLE;

  void create() {
    VkDebugUtilsMessengerCreateInfoEXT dbg{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    dbg.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    dbg.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                      VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    dbg.pfnUserCallback = host_callback;
    dbg.pUserData = &log;
    const char* layer = "VK_LAYER_KHRONOS_validation";
    const char* ext = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "host engine";
    app.apiVersion = VK_API_VERSION_1_2;
    VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ci.pNext = &dbg;
    ci.pApplicationInfo = &app;
    ci.enabledLayerCount = 1;
    ci.ppEnabledLayerNames = &layer;
    ci.enabledExtensionCount = 1;
    ci.ppEnabledExtensionNames = &ext;
    REQUIRE(vkCreateInstance(&ci, nullptr, &instance) == VK_SUCCESS);
    auto create_messenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
    REQUIRE(create_messenger(instance, &dbg, nullptr, &messenger) == VK_SUCCESS);

    uint32_t n = 0;
    vkEnumeratePhysicalDevices(instance, &n, nullptr);
    std::vector<VkPhysicalDevice> devices(n);
    vkEnumeratePhysicalDevices(instance, &n, devices.data());
    for (VkPhysicalDevice d : devices) {  // a host picks its own way: the first 1.2 device with compute
      VkPhysicalDeviceProperties p{};
      vkGetPhysicalDeviceProperties(d, &p);
      if (p.apiVersion < VK_API_VERSION_1_2) continue;
      uint32_t fc = 0;
      vkGetPhysicalDeviceQueueFamilyProperties(d, &fc, nullptr);
      std::vector<VkQueueFamilyProperties> fams(fc);
      vkGetPhysicalDeviceQueueFamilyProperties(d, &fc, fams.data());
      for (uint32_t f = 0; f < fc; ++f) {
        if (fams[f].queueFlags & VK_QUEUE_COMPUTE_BIT) {
          physical = d;
          family = f;
          break;
        }
      }
      if (physical) break;
    }
    REQUIRE(physical != VK_NULL_HANDLE);
    const float prio = 1.0f;
    VkDeviceQueueCreateInfo q{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    q.queueFamilyIndex = family;
    q.queueCount = 1;
    q.pQueuePriorities = &prio;
    VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};  // no optional features: sonovox must cope
    di.queueCreateInfoCount = 1;
    di.pQueueCreateInfos = &q;
    REQUIRE(vkCreateDevice(physical, &di, nullptr, &device) == VK_SUCCESS);
    vkGetDeviceQueue(device, family, 0, &queue);
  }

  void destroy() {
    if (device) vkDestroyDevice(device, nullptr);  // leaks of sonovox objects would be reported here
    if (messenger) {
      reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"))(instance, messenger, nullptr);
    }
    if (instance) vkDestroyInstance(instance, nullptr);
    device = VK_NULL_HANDLE;
    messenger = VK_NULL_HANDLE;
    instance = VK_NULL_HANDLE;
  }
};

// The host's device still works: fill a buffer with vkCmdFillBuffer and read it back, all raw Vulkan.
uint32_t host_fill_and_read(HostDevice& h, uint32_t value) {
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.size = 256;
  bi.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  VkBuffer buf = VK_NULL_HANDLE;
  REQUIRE(vkCreateBuffer(h.device, &bi, nullptr, &buf) == VK_SUCCESS);
  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(h.device, buf, &req);
  VkPhysicalDeviceMemoryProperties mp{};
  vkGetPhysicalDeviceMemoryProperties(h.physical, &mp);
  uint32_t type = UINT32_MAX;
  const VkMemoryPropertyFlags want = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  for (uint32_t i = 0; i < mp.memoryTypeCount && type == UINT32_MAX; ++i) {
    if ((req.memoryTypeBits & (1u << i)) && (mp.memoryTypes[i].propertyFlags & want) == want) type = i;
  }
  REQUIRE(type != UINT32_MAX);
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = type;
  VkDeviceMemory mem = VK_NULL_HANDLE;
  REQUIRE(vkAllocateMemory(h.device, &ai, nullptr, &mem) == VK_SUCCESS);
  REQUIRE(vkBindBufferMemory(h.device, buf, mem, 0) == VK_SUCCESS);

  VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pi.queueFamilyIndex = h.family;
  VkCommandPool pool = VK_NULL_HANDLE;
  REQUIRE(vkCreateCommandPool(h.device, &pi, nullptr, &pool) == VK_SUCCESS);
  VkCommandBufferAllocateInfo cai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  cai.commandPool = pool;
  cai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  cai.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  REQUIRE(vkAllocateCommandBuffers(h.device, &cai, &cmd) == VK_SUCCESS);
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  REQUIRE(vkBeginCommandBuffer(cmd, &begin) == VK_SUCCESS);
  vkCmdFillBuffer(cmd, buf, 0, VK_WHOLE_SIZE, value);
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, nullptr, 0, nullptr);
  REQUIRE(vkEndCommandBuffer(cmd) == VK_SUCCESS);
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  REQUIRE(vkQueueSubmit(h.queue, 1, &si, VK_NULL_HANDLE) == VK_SUCCESS);
  REQUIRE(vkQueueWaitIdle(h.queue) == VK_SUCCESS);
  void* p = nullptr;
  REQUIRE(vkMapMemory(h.device, mem, 0, VK_WHOLE_SIZE, 0, &p) == VK_SUCCESS);
  uint32_t got = 0;
  std::memcpy(&got, static_cast<const char*>(p) + 100, sizeof got);
  vkUnmapMemory(h.device, mem);
  vkDestroyCommandPool(h.device, pool, nullptr);
  vkDestroyBuffer(h.device, buf, nullptr);
  vkFreeMemory(h.device, mem, nullptr);
  return got;
}

}  // namespace

TEST_CASE("a borrowed device runs sonovox work and survives the Context", "[vulkan][borrowed]") {
  HostDevice host;
  host.create();
  {
    sg::ContextDesc desc;
    desc.validation = true;
    desc.borrowed = sg::BorrowedDevice{.instance = host.instance,
                                       .physical = host.physical,
                                       .device = host.device,
                                       .queue_family = host.family,
                                       .queue = host.queue,
                                       .enabled = {},
                                       .debug_utils = true};
    auto ctx = SVX_REQUIRE_OK(sg::Context::create(desc));
    REQUIRE(ctx.borrowed());
    REQUIRE(ctx.device() == host.device);
    REQUIRE(ctx.queue() == host.queue);
    CHECK(ctx.info().borrowed);
    CHECK_FALSE(ctx.features().buffer_device_address);  // the host enabled none
    CHECK_FALSE(sg::Buffer::create(ctx, {.size = 64, .device_address = true}).ok());

    const uint32_t count = 100'000;
    auto pipe = SVX_REQUIRE_OK(sg::ComputePipeline::create(ctx, {.spirv = kTestFillCompSpv,
                                                                 .storage_buffer_count = 1,
                                                                 .push_constant_size = sizeof(sh::TestFillPush),
                                                                 .specialization = {64}}));
    auto out = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = count * 4ull}));
    auto pool = SVX_REQUIRE_OK(sg::DescriptorPool::create(ctx, {.max_sets = 1, .max_storage_buffers = 1}));
    const VkDescriptorSet set = SVX_REQUIRE_OK(pool.allocate_storage_set(ctx, pipe, {{0, &out}}));
    auto timer = SVX_REQUIRE_OK(sg::TimestampPool::create(ctx, 1));
    SVX_REQUIRE_OK(ctx.submit_and_wait([&](VkCommandBuffer cmd) -> sonovox::Status {
      timer.reset(cmd);
      const uint32_t s = timer.begin(cmd, "fill");
      pipe.bind(cmd);
      pipe.bind_set(cmd, set);
      pipe.push(cmd, sh::TestFillPush{.seed = 3u});
      auto n = sg::dispatch_1d(ctx, cmd, pipe, count, 64);
      timer.end(cmd, s);
      return n ? sonovox::ok_status() : sonovox::Status(n.error());
    }));
    std::vector<uint32_t> got(count);
    SVX_REQUIRE_OK(sg::readback(ctx, out, std::span<uint32_t>(got)));
    for (uint32_t i = 0; i < count; ++i) {
      if (got[i] != ((i * 2654435761u) ^ 3u)) FAIL("element " << i << " is " << got[i]);
    }
    CHECK(SVX_REQUIRE_OK(timer.milliseconds(0)) >= 0.0);
    SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
  }  // wrappers, then the Context: only sonovox's own objects are destroyed

  {
    INFO(joined(host.log));
    CHECK(host_fill_and_read(host, 0xABCD1234u) == 0xABCD1234u);
  }
  host.destroy();
  INFO(joined(host.log));
  REQUIRE(host.log.messages.empty());  // includes leak reports of vkDestroyDevice
}

TEST_CASE("borrowing checks what it is given", "[vulkan][borrowed]") {
  HostDevice host;
  host.create();
  {
    sg::ContextDesc desc;
    desc.validation = true;
    desc.borrowed = sg::BorrowedDevice{.instance = host.instance, .physical = host.physical, .device = host.device,
                                       .queue_family = host.family, .queue = VK_NULL_HANDLE, .debug_utils = true};
    auto no_queue = sg::Context::create(desc);
    REQUIRE_FALSE(no_queue.ok());
    CHECK(no_queue.error().code == sonovox::ErrorCode::InvalidArgument);

    desc.borrowed->queue = host.queue;
    desc.borrowed->queue_family = 1000;
    CHECK_FALSE(sg::Context::create(desc).ok());

    desc.borrowed->queue_family = host.family;
    desc.borrowed->debug_utils = false;  // validation wanted but no way to collect it
    auto no_utils = sg::Context::create(desc);
    REQUIRE_FALSE(no_utils.ok());
    CHECK(no_utils.error().message.find("debug_utils") != std::string::npos);

    desc.validation = false;  // fine without validation
    auto plain = SVX_REQUIRE_OK(sg::Context::create(desc));
    CHECK_FALSE(plain.validation_enabled());
  }
  host.destroy();
  INFO(joined(host.log));
  REQUIRE(host.log.messages.empty());
}
