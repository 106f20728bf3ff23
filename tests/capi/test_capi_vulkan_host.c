/* A host engine with its OWN Vulkan instance and device (validation layer + debug messenger on: any
 * warning or error fails), as Unity hands them to a native plugin. It passes them to libsonovox, has the
 * ultrasound image rendered into its VkImages (R8 and RGBA8; one hand-off with semaphores), reads them
 * back with raw Vulkan and compares them with the CPU-buffer path of the same scan. Compiled as C99. */
#include <string.h>

#include <vulkan/vulkan.h>

#include "capi_test.h"

static int g_messages = 0;

static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                 VkDebugUtilsMessageTypeFlagsEXT type,
                                                 const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  (void)type;
  (void)user;
  if (data && data->pMessageIdName && strstr(data->pMessageIdName, "Loader Message")) return VK_FALSE;
  ++g_messages;
  fprintf(stderr, "host validation (%d): %s\n", (int)severity, data && data->pMessage ? data->pMessage : "?");
  return VK_FALSE;
}

#define VK_OK(call)                                                               \
  do {                                                                            \
    VkResult r_ = (call);                                                         \
    if (r_ != VK_SUCCESS) {                                                       \
      fprintf(stderr, "%s:%d: %s -> VkResult %d\n", __FILE__, __LINE__, #call, (int)r_); \
      exit(1);                                                                    \
    }                                                                             \
  } while (0)

typedef struct Host {
  VkInstance instance;
  VkDebugUtilsMessengerEXT messenger;
  VkPhysicalDevice physical;
  VkDevice device;
  uint32_t family;
  VkQueue queue;
  VkCommandPool pool;
} Host;

static void host_create(Host* h) {
  const char* layer = "VK_LAYER_KHRONOS_validation";
  const char* ext = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
  VkDebugUtilsMessengerCreateInfoEXT dbg;
  VkApplicationInfo app;
  VkInstanceCreateInfo ci;
  PFN_vkCreateDebugUtilsMessengerEXT create_messenger;
  VkPhysicalDevice devices[16];
  uint32_t n = 16, d, f;
  float prio = 1.0f;
  VkDeviceQueueCreateInfo q;
  VkDeviceCreateInfo di;
  VkCommandPoolCreateInfo pi;

  memset(h, 0, sizeof *h);
  memset(&dbg, 0, sizeof dbg);
  dbg.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
  dbg.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  dbg.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  dbg.pfnUserCallback = on_message;
  memset(&app, 0, sizeof app);
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "capi vulkan host";
  app.apiVersion = VK_API_VERSION_1_2;
  memset(&ci, 0, sizeof ci);
  ci.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  ci.pNext = &dbg;
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = 1;
  ci.ppEnabledLayerNames = &layer;
  ci.enabledExtensionCount = 1;
  ci.ppEnabledExtensionNames = &ext;
  VK_OK(vkCreateInstance(&ci, NULL, &h->instance));
  create_messenger = (PFN_vkCreateDebugUtilsMessengerEXT)vkGetInstanceProcAddr(h->instance, "vkCreateDebugUtilsMessengerEXT");
  VK_OK(create_messenger(h->instance, &dbg, NULL, &h->messenger));

  /* The host's choice: lavapipe when present (the CI device), else the first 1.2 device with compute. */
  VK_OK(vkEnumeratePhysicalDevices(h->instance, &n, devices) < 0 ? VK_ERROR_INITIALIZATION_FAILED : VK_SUCCESS);
  h->family = UINT32_MAX;
  for (d = 0; d < n; ++d) {
    VkPhysicalDeviceProperties p;
    VkQueueFamilyProperties fams[16];
    uint32_t fc = 16;
    vkGetPhysicalDeviceProperties(devices[d], &p);
    if (p.apiVersion < VK_API_VERSION_1_2) continue;
    vkGetPhysicalDeviceQueueFamilyProperties(devices[d], &fc, fams);
    for (f = 0; f < fc; ++f) {
      if ((fams[f].queueFlags & VK_QUEUE_COMPUTE_BIT) &&
          (h->physical == VK_NULL_HANDLE || p.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU)) {
        h->physical = devices[d];
        h->family = f;
        break;
      }
    }
  }
  if (h->physical == VK_NULL_HANDLE) {
    fprintf(stderr, "no Vulkan 1.2 device with a compute queue\n");
    exit(1);
  }
  memset(&q, 0, sizeof q);
  q.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  q.queueFamilyIndex = h->family;
  q.queueCount = 1;
  q.pQueuePriorities = &prio;
  memset(&di, 0, sizeof di);
  di.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  di.queueCreateInfoCount = 1;
  di.pQueueCreateInfos = &q;
  VK_OK(vkCreateDevice(h->physical, &di, NULL, &h->device));
  vkGetDeviceQueue(h->device, h->family, 0, &h->queue);
  memset(&pi, 0, sizeof pi);
  pi.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
  pi.queueFamilyIndex = h->family;
  VK_OK(vkCreateCommandPool(h->device, &pi, NULL, &h->pool));
}

static void host_destroy(Host* h) {
  PFN_vkDestroyDebugUtilsMessengerEXT destroy_messenger =
      (PFN_vkDestroyDebugUtilsMessengerEXT)vkGetInstanceProcAddr(h->instance, "vkDestroyDebugUtilsMessengerEXT");
  vkDestroyCommandPool(h->device, h->pool, NULL);
  vkDestroyDevice(h->device, NULL); /* leaked sonovox objects would be reported here */
  destroy_messenger(h->instance, h->messenger, NULL);
  vkDestroyInstance(h->instance, NULL);
}

static uint32_t memory_type(Host* h, uint32_t bits, VkMemoryPropertyFlags want) {
  VkPhysicalDeviceMemoryProperties mp;
  uint32_t i;
  vkGetPhysicalDeviceMemoryProperties(h->physical, &mp);
  for (i = 0; i < mp.memoryTypeCount; ++i) {
    if ((bits & (1u << i)) && (mp.memoryTypes[i].propertyFlags & want) == want) return i;
  }
  fprintf(stderr, "no memory type\n");
  exit(1);
}

typedef struct HostImage {
  VkImage image;
  VkDeviceMemory memory;
} HostImage;

static HostImage image_create(Host* h, VkFormat format, uint32_t w, uint32_t hgt) {
  HostImage img;
  VkImageCreateInfo ii;
  VkMemoryRequirements req;
  VkMemoryAllocateInfo ai;
  memset(&ii, 0, sizeof ii);
  ii.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO;
  ii.imageType = VK_IMAGE_TYPE_2D;
  ii.format = format;
  ii.extent.width = w;
  ii.extent.height = hgt;
  ii.extent.depth = 1;
  ii.mipLevels = 1;
  ii.arrayLayers = 1;
  ii.samples = VK_SAMPLE_COUNT_1_BIT;
  ii.tiling = VK_IMAGE_TILING_OPTIMAL;
  ii.usage = VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
  ii.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VK_OK(vkCreateImage(h->device, &ii, NULL, &img.image));
  vkGetImageMemoryRequirements(h->device, img.image, &req);
  memset(&ai, 0, sizeof ai);
  ai.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = memory_type(h, req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  VK_OK(vkAllocateMemory(h->device, &ai, NULL, &img.memory));
  VK_OK(vkBindImageMemory(h->device, img.image, img.memory, 0));
  return img;
}

/* Host-side read-back: the image is in TRANSFER_SRC_OPTIMAL (sonovox's new_layout); copy it into a
 * host-visible buffer, optionally waiting on `wait` first (the semaphore sonovox signalled). */
static void image_read(Host* h, VkImage image, uint32_t w, uint32_t hgt, uint32_t bpp, VkSemaphore wait, uint8_t* dst) {
  VkBufferCreateInfo bi;
  VkBuffer buf;
  VkMemoryRequirements req;
  VkMemoryAllocateInfo ai;
  VkDeviceMemory mem;
  VkCommandBufferAllocateInfo cai;
  VkCommandBuffer cmd;
  VkCommandBufferBeginInfo begin;
  VkBufferImageCopy region;
  VkMemoryBarrier mb;
  VkSubmitInfo si;
  VkPipelineStageFlags stage = VK_PIPELINE_STAGE_TRANSFER_BIT;
  void* p = NULL;
  const VkDeviceSize size = (VkDeviceSize)w * hgt * bpp;

  memset(&bi, 0, sizeof bi);
  bi.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  bi.size = size;
  bi.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  VK_OK(vkCreateBuffer(h->device, &bi, NULL, &buf));
  vkGetBufferMemoryRequirements(h->device, buf, &req);
  memset(&ai, 0, sizeof ai);
  ai.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = memory_type(h, req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
  VK_OK(vkAllocateMemory(h->device, &ai, NULL, &mem));
  VK_OK(vkBindBufferMemory(h->device, buf, mem, 0));
  memset(&cai, 0, sizeof cai);
  cai.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  cai.commandPool = h->pool;
  cai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  cai.commandBufferCount = 1;
  VK_OK(vkAllocateCommandBuffers(h->device, &cai, &cmd));
  memset(&begin, 0, sizeof begin);
  begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_OK(vkBeginCommandBuffer(cmd, &begin));
  memset(&region, 0, sizeof region);
  region.imageSubresource.aspectMask = VK_IMAGE_ASPECT_COLOR_BIT;
  region.imageSubresource.layerCount = 1;
  region.imageExtent.width = w;
  region.imageExtent.height = hgt;
  region.imageExtent.depth = 1;
  vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buf, 1, &region);
  memset(&mb, 0, sizeof mb);
  mb.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  mb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, NULL, 0, NULL);
  VK_OK(vkEndCommandBuffer(cmd));
  memset(&si, 0, sizeof si);
  si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  si.waitSemaphoreCount = wait != VK_NULL_HANDLE ? 1 : 0;
  si.pWaitSemaphores = &wait;
  si.pWaitDstStageMask = &stage;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  VK_OK(vkQueueSubmit(h->queue, 1, &si, VK_NULL_HANDLE));
  VK_OK(vkQueueWaitIdle(h->queue));
  VK_OK(vkMapMemory(h->device, mem, 0, VK_WHOLE_SIZE, 0, &p));
  memcpy(dst, p, (size_t)size);
  vkUnmapMemory(h->device, mem);
  vkFreeCommandBuffers(h->device, h->pool, 1, &cmd);
  vkDestroyBuffer(h->device, buf, NULL);
  vkFreeMemory(h->device, mem, NULL);
}

int main(void) {
  Host h;
  svx_vulkan_device vd;
  svx_context_desc cd;
  svx_context* ctx = NULL;
  svx_body* body = NULL;
  svx_simulator_desc sd;
  svx_simulator* sim = NULL;
  svx_probe_desc probe;
  svx_placement at;
  svx_scan_output out;
  svx_vulkan_image_target t;
  svx_context_info info;
  HostImage r8, rgba;
  VkSemaphore ready, done;
  VkSemaphoreCreateInfo sci;
  uint8_t *cpu, *cpu_again, *gpu_r8, *gpu_rgba;
  size_t px, i, diff_r8 = 0, diff_rgba = 0, lit = 0;

  host_create(&h);
  REQUIRE_OK(NULL, svx_vulkan_device_init(&vd));
  vd.instance = h.instance;
  vd.physical_device = h.physical;
  vd.device = h.device;
  vd.queue_family = h.family;
  vd.queue = h.queue;
  vd.features = 0; /* the host enabled no optional features: sonovox must cope */
  vd.debug_utils = 1;
  REQUIRE_OK(NULL, svx_context_desc_init(&cd));
  cd.flags = SVX_CONTEXT_VALIDATION;
  cd.vulkan = &vd;
  REQUIRE_OK(NULL, svx_context_create(&cd, &ctx));
  REQUIRE_OK(ctx, svx_body_load(ctx, "phantom", &body));
  REQUIRE_OK(ctx, svx_simulator_desc_init(&sd));
  sd.body = body;
  REQUIRE_OK(ctx, svx_simulator_create(ctx, &sd, &sim));

  liver_view(&probe, &at);
  probe.lines = 128; /* a smaller frame keeps the test quick; the path is the same */
  probe.samples = 512;
  probe.image_width = 320;
  probe.image_height = 256;
  px = (size_t)probe.image_width * probe.image_height;
  cpu = (uint8_t*)malloc(px);
  cpu_again = (uint8_t*)malloc(px);
  gpu_r8 = (uint8_t*)malloc(px);
  gpu_rgba = (uint8_t*)malloc(px * 4);

  /* Frame 1: into the host's R8 image, with CPU copies of the same scan. */
  r8 = image_create(&h, VK_FORMAT_R8_UNORM, probe.image_width, probe.image_height);
  rgba = image_create(&h, VK_FORMAT_R8G8B8A8_UNORM, probe.image_width, probe.image_height);
  REQUIRE_OK(ctx, svx_scan_output_init(&out));
  out.image = cpu;
  out.image_size = px;
  REQUIRE_OK(ctx, svx_vulkan_image_target_init(&t));
  t.format = SVX_IMAGE_R8_UNORM;
  t.image = (uint64_t)(uintptr_t)r8.image;
  t.width = probe.image_width;
  t.height = probe.image_height;
  t.old_layout = VK_IMAGE_LAYOUT_UNDEFINED;
  t.new_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  REQUIRE_OK(ctx, svx_simulator_scan_to_vulkan_image(sim, &probe, &at, &t, &out));
  image_read(&h, r8.image, probe.image_width, probe.image_height, 1, VK_NULL_HANDLE, gpu_r8);

  /* Frame 2: the same scan into the RGBA8 image with the semaphore hand-off: sonovox waits on `ready`
   * (signalled by an empty host submission) and signals `done`, which the host's read-back waits on. */
  memset(&sci, 0, sizeof sci);
  sci.sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO;
  VK_OK(vkCreateSemaphore(h.device, &sci, NULL, &ready));
  VK_OK(vkCreateSemaphore(h.device, &sci, NULL, &done));
  {
    VkSubmitInfo si;
    memset(&si, 0, sizeof si);
    si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
    si.signalSemaphoreCount = 1;
    si.pSignalSemaphores = &ready;
    VK_OK(vkQueueSubmit(h.queue, 1, &si, VK_NULL_HANDLE));
  }
  t.format = SVX_IMAGE_RGBA8_UNORM;
  t.image = (uint64_t)(uintptr_t)rgba.image;
  t.wait_semaphore = (uint64_t)(uintptr_t)ready;
  t.wait_stage_mask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  t.signal_semaphore = (uint64_t)(uintptr_t)done;
  out.image = cpu_again;
  REQUIRE_OK(ctx, svx_simulator_scan_to_vulkan_image(sim, &probe, &at, &t, &out));
  image_read(&h, rgba.image, probe.image_width, probe.image_height, 4, done, gpu_rgba);

  for (i = 0; i < px; ++i) {
    if (gpu_r8[i] != cpu[i]) ++diff_r8;
    if (gpu_rgba[4 * i] != cpu[i] || gpu_rgba[4 * i + 1] != cpu[i] || gpu_rgba[4 * i + 2] != cpu[i] ||
        gpu_rgba[4 * i + 3] != 255) {
      ++diff_rgba;
    }
    if (cpu[i]) ++lit;
  }
  fprintf(stderr, "R8 differs in %lu px, RGBA8 in %lu px, %lu lit px\n", (unsigned long)diff_r8,
          (unsigned long)diff_rgba, (unsigned long)lit);
  CHECK(lit > px / 5);  /* a real image, not an empty one read back as empty */
  CHECK(memcmp(cpu, cpu_again, px) == 0);
  CHECK(diff_r8 == 0);
  CHECK(diff_rgba == 0);
  {
    uint32_t n = 0, k;
    int have_copy = 0;
    REQUIRE_OK(ctx, svx_simulator_stage_count(sim, &n));
    for (k = 0; k < n; ++k) {
      const char* name = NULL;
      REQUIRE_OK(ctx, svx_simulator_stage(sim, k, &name, NULL));
      if (!strcmp(name, "host_image_copy")) have_copy = 1;
    }
    CHECK(have_copy);
  }

  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  REQUIRE_OK(ctx, svx_context_get_info(ctx, &info));
  CHECK(info.borrowed == 1);
  CHECK(info.queue_family == h.family);
  CHECK(info.validation_messages == 0);

  REQUIRE_OK(ctx, svx_simulator_destroy(sim));
  REQUIRE_OK(ctx, svx_body_destroy(body));
  REQUIRE_OK(NULL, svx_context_destroy(ctx));
  /* The host's device still works after sonovox is gone. */
  VK_OK(vkDeviceWaitIdle(h.device));
  vkDestroySemaphore(h.device, ready, NULL);
  vkDestroySemaphore(h.device, done, NULL);
  vkDestroyImage(h.device, r8.image, NULL);
  vkFreeMemory(h.device, r8.memory, NULL);
  vkDestroyImage(h.device, rgba.image, NULL);
  vkFreeMemory(h.device, rgba.memory, NULL);
  host_destroy(&h);
  CHECK(g_messages == 0);
  free(cpu); free(cpu_again); free(gpu_r8); free(gpu_rgba);
  if (g_failures) fprintf(stderr, "%d check(s) failed, %d host validation message(s)\n", g_failures, g_messages);
  return g_failures ? 1 : 0;
}
