// GLFW window, Vulkan instance/device with presentation, swapchain.
#include "sim_window.h"

#include <cstring>
#include <utility>

namespace sonovox::sim {

WindowDevice::~WindowDevice() {
  if (device != VK_NULL_HANDLE) {
    vkDeviceWaitIdle(device);
    vkDestroyDevice(device, nullptr);
  }
  if (surface != VK_NULL_HANDLE) vkDestroySurfaceKHR(instance, surface, nullptr);
  if (instance != VK_NULL_HANDLE) vkDestroyInstance(instance, nullptr);
  if (window) glfwDestroyWindow(window);
  glfwTerminate();
}

Result<std::unique_ptr<WindowDevice>> create_window_device(int width, int height, const std::string& title,
                                                            bool validation) {
  if (!glfwInit()) {
    return fail(ErrorCode::Unsupported, "sim: glfwInit failed (no X display? run under xvfb-run or set DISPLAY)");
  }
  auto wd = std::make_unique<WindowDevice>();
  if (!glfwVulkanSupported()) return fail(ErrorCode::Unsupported, "sim: GLFW finds no Vulkan loader");
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
  wd->window = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!wd->window) return fail(ErrorCode::Unsupported, "sim: cannot open a ", width, "x", height, " window");

  uint32_t n = 0;
  const char** glfw_exts = glfwGetRequiredInstanceExtensions(&n);
  std::vector<const char*> exts(glfw_exts, glfw_exts + n);
  std::vector<const char*> layers;
  if (validation) {
    exts.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    layers.push_back("VK_LAYER_KHRONOS_validation");
  }
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "sonovox-sim";
  app.apiVersion = VK_API_VERSION_1_2;
  VkInstanceCreateInfo ii{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ii.pApplicationInfo = &app;
  ii.enabledExtensionCount = uint32_t(exts.size());
  ii.ppEnabledExtensionNames = exts.data();
  ii.enabledLayerCount = uint32_t(layers.size());
  ii.ppEnabledLayerNames = layers.data();
  if (VkResult r = vkCreateInstance(&ii, nullptr, &wd->instance); r != VK_SUCCESS) {
    return fail(ErrorCode::Unsupported, "sim: vkCreateInstance with window-system extensions failed (", int(r), ")");
  }
  wd->validation = validation;
  if (VkResult r = glfwCreateWindowSurface(wd->instance, wd->window, nullptr, &wd->surface); r != VK_SUCCESS) {
    return fail(ErrorCode::Unsupported, "sim: glfwCreateWindowSurface failed (", int(r), ")");
  }
  // The first device with a graphics queue that can present; SONOVOX_GPU (substring) picks by name.
  uint32_t count = 0;
  vkEnumeratePhysicalDevices(wd->instance, &count, nullptr);
  std::vector<VkPhysicalDevice> devices(count);
  vkEnumeratePhysicalDevices(wd->instance, &count, devices.data());
  const char* want = std::getenv("SONOVOX_GPU");
  for (VkPhysicalDevice pd : devices) {
    VkPhysicalDeviceProperties props{};
    vkGetPhysicalDeviceProperties(pd, &props);
    if (want && *want && !strcasestr(props.deviceName, want)) continue;
    if (props.apiVersion < VK_API_VERSION_1_2) continue;
    uint32_t nq = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &nq, nullptr);
    std::vector<VkQueueFamilyProperties> qf(nq);
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &nq, qf.data());
    for (uint32_t q = 0; q < nq; ++q) {
      VkBool32 present = VK_FALSE;
      vkGetPhysicalDeviceSurfaceSupportKHR(pd, q, wd->surface, &present);
      const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
      if (present && (qf[q].queueFlags & need) == need) {
        wd->physical = pd;
        wd->queue_family = q;
        break;
      }
    }
    if (wd->physical) break;
  }
  if (!wd->physical) return fail(ErrorCode::NotFound, "sim: no Vulkan 1.2 device can draw and present to the window");
  const float prio = 1.0f;
  VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qi.queueFamilyIndex = wd->queue_family;
  qi.queueCount = 1;
  qi.pQueuePriorities = &prio;
  const char* dev_exts[] = {VK_KHR_SWAPCHAIN_EXTENSION_NAME};
  VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  di.queueCreateInfoCount = 1;
  di.pQueueCreateInfos = &qi;
  di.enabledExtensionCount = 1;
  di.ppEnabledExtensionNames = dev_exts;
  if (VkResult r = vkCreateDevice(wd->physical, &di, nullptr, &wd->device); r != VK_SUCCESS) {
    return fail(ErrorCode::Unsupported, "sim: vkCreateDevice with VK_KHR_swapchain failed (", int(r), ")");
  }
  vkGetDeviceQueue(wd->device, wd->queue_family, 0, &wd->queue);
  return wd;
}

Result<VkFormat> choose_surface_format(const WindowDevice& wd) {
  uint32_t n = 0;
  vkGetPhysicalDeviceSurfaceFormatsKHR(wd.physical, wd.surface, &n, nullptr);
  std::vector<VkSurfaceFormatKHR> formats(n);
  vkGetPhysicalDeviceSurfaceFormatsKHR(wd.physical, wd.surface, &n, formats.data());
  if (formats.empty()) return fail(ErrorCode::Unsupported, "sim: the surface offers no formats");
  for (VkFormat f : {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM}) {
    for (const auto& sf : formats) {
      if (sf.format == f) return f;
    }
  }
  return formats[0].format;
}

Swapchain::Swapchain(Swapchain&& o) noexcept
    : handle(std::exchange(o.handle, VK_NULL_HANDLE)), device(o.device), format(o.format), extent(o.extent),
      images(std::move(o.images)), views(std::move(o.views)), transfer_src(o.transfer_src) {}
Swapchain& Swapchain::operator=(Swapchain&& o) noexcept {
  if (this != &o) {
    views.clear();
    if (handle) vkDestroySwapchainKHR(device, handle, nullptr);
    handle = std::exchange(o.handle, VK_NULL_HANDLE);
    device = o.device;
    format = o.format;
    extent = o.extent;
    images = std::move(o.images);
    views = std::move(o.views);
    transfer_src = o.transfer_src;
  }
  return *this;
}
Swapchain::~Swapchain() {
  views.clear();
  if (handle) vkDestroySwapchainKHR(device, handle, nullptr);
}

Result<Swapchain> create_swapchain(const WindowDevice& wd, VkFormat format, VkSwapchainKHR old) {
  VkSurfaceCapabilitiesKHR caps{};
  vkGetPhysicalDeviceSurfaceCapabilitiesKHR(wd.physical, wd.surface, &caps);
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(wd.window, &fw, &fh);
  Swapchain sc;
  sc.device = wd.device;
  sc.format = format;
  sc.extent = caps.currentExtent.width != UINT32_MAX ? caps.currentExtent : VkExtent2D{uint32_t(fw), uint32_t(fh)};
  if (sc.extent.width == 0 || sc.extent.height == 0) return fail(ErrorCode::InvalidArgument, "sim: window minimised");
  sc.transfer_src = (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT) != 0;
  VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  ci.surface = wd.surface;
  ci.minImageCount = std::max(caps.minImageCount, 2u);
  if (caps.maxImageCount) ci.minImageCount = std::min(ci.minImageCount, caps.maxImageCount);
  ci.imageFormat = format;
  ci.imageColorSpace = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
  ci.imageExtent = sc.extent;
  ci.imageArrayLayers = 1;
  ci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | (sc.transfer_src ? VK_IMAGE_USAGE_TRANSFER_SRC_BIT : 0);
  ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ci.preTransform = caps.currentTransform;
  ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  ci.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // vsync; always available
  ci.clipped = VK_TRUE;
  ci.oldSwapchain = old;
  if (VkResult r = vkCreateSwapchainKHR(wd.device, &ci, nullptr, &sc.handle); r != VK_SUCCESS) {
    return fail(ErrorCode::Unsupported, "sim: vkCreateSwapchainKHR failed (", int(r), ")");
  }
  uint32_t n = 0;
  vkGetSwapchainImagesKHR(wd.device, sc.handle, &n, nullptr);
  sc.images.resize(n);
  vkGetSwapchainImagesKHR(wd.device, sc.handle, &n, sc.images.data());
  for (VkImage img : sc.images) {
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = img;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = format;
    vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageView view = VK_NULL_HANDLE;
    if (VkResult r = vkCreateImageView(wd.device, &vi, nullptr, &view); r != VK_SUCCESS) {
      return fail(ErrorCode::Internal, "sim: vkCreateImageView of a swapchain image failed (", int(r), ")");
    }
    sc.views.push_back(gpu::ImageView::wrap(wd.device, view, gpu::Ownership::Owned));
  }
  return sc;
}

}  // namespace sonovox::sim
