#pragma once
// The simulator's window: GLFW + a Vulkan instance/device with a surface and swapchain (FIFO = vsync),
// created by this host and lent to sonovox through gpu::ContextDesc::borrowed — the way any host
// engine embeds sonovox. Every handle is held by an RAII owner below; the swapchain is rebuilt on resize.
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <memory>
#include <string>
#include <vector>

#include "sonovox/gpu/gpu.h"
#include "sonovox/gpu/graphics.h"
#include "sonovox/result.h"

namespace sonovox::sim {

// The instance, surface, device and window, destroyed in reverse order (after the Context).
struct WindowDevice {
  GLFWwindow* window = nullptr;
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;  // unused: the Context adds its own
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  uint32_t queue_family = 0;
  VkQueue queue = VK_NULL_HANDLE;
  bool validation = false;
  WindowDevice() = default;
  WindowDevice(const WindowDevice&) = delete;
  WindowDevice& operator=(const WindowDevice&) = delete;
  ~WindowDevice();
};

Result<std::unique_ptr<WindowDevice>> create_window_device(int width, int height, const std::string& title,
                                                            bool validation);

struct Swapchain {
  VkSwapchainKHR handle = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_B8G8R8A8_UNORM;
  VkExtent2D extent{};
  std::vector<VkImage> images;
  std::vector<gpu::ImageView> views;
  bool transfer_src = false;  // screenshots can copy from the images
  Swapchain() = default;
  Swapchain(Swapchain&&) noexcept;
  Swapchain& operator=(Swapchain&&) noexcept;
  ~Swapchain();
};

// A FIFO (vsync) swapchain of the window's framebuffer size; `old` is retired.
Result<Swapchain> create_swapchain(const WindowDevice& wd, VkFormat preferred, VkSwapchainKHR old = VK_NULL_HANDLE);
// The surface format create_swapchain will choose (B8G8R8A8_UNORM or R8G8B8A8_UNORM when offered).
Result<VkFormat> choose_surface_format(const WindowDevice& wd);

}  // namespace sonovox::sim
