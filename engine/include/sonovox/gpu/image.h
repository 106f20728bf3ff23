#pragma once
// Image: a 2D VkImage in device-local memory with one VkImageView over all its mips. Move-only.
//
//   auto img = Image::create(ctx, {.width = 512, .height = 512, .format = VK_FORMAT_R8G8B8A8_UNORM,
//                                  .usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT});
//
// Images start in VK_IMAGE_LAYOUT_UNDEFINED; the wrapper does not track layouts (the renderer's job):
// record transition_image() where the layout changes. Every image also gets TRANSFER_SRC | TRANSFER_DST.
#include <cstdint>

#include <vulkan/vulkan.h>

#include "sonovox/gpu/device_object.h"
#include "sonovox/gpu/ownership.h"
#include "sonovox/result.h"

namespace sonovox::gpu {

class Context;

struct ImageDesc {
  uint32_t width = 0;
  uint32_t height = 0;
  VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
  VkImageUsageFlags usage = VK_IMAGE_USAGE_SAMPLED_BIT;
  uint32_t mip_levels = 1;
  const char* debug_name = nullptr;
};

class Image {
 public:
  // Fails with Unsupported when the device cannot make this format/usage/size combination.
  static Result<Image> create(const Context& ctx, const ImageDesc& desc);
  static Image wrap(VkDevice device, VkImage image, VkImageView view, VkDeviceMemory memory,
                    const ImageDesc& desc, Ownership ownership = Ownership::Borrowed);

  // Move-only (device_object.h).

  struct Released {
    VkImage image;
    VkImageView view;
    VkDeviceMemory memory;
  };
  Released release();

  explicit operator bool() const { return s_->image != VK_NULL_HANDLE; }
  VkImage handle() const { return s_->image; }
  // VK_NULL_HANDLE when the usage allows no view (e.g. transfer-only images).
  VkImageView view() const { return s_->view; }
  VkDeviceMemory memory() const { return s_->memory; }
  VkFormat format() const { return s_->desc.format; }
  VkExtent2D extent() const { return {s_->desc.width, s_->desc.height}; }
  uint32_t mip_levels() const { return s_->desc.mip_levels; }
  VkImageUsageFlags usage() const { return s_->desc.usage; }
  VkImageAspectFlags aspect() const { return s_->aspect; }
  bool owned() const { return s_->ownership == Ownership::Owned; }

 private:
  struct State {
    DeviceRef device;
    VkImage image = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    ImageDesc desc;
    VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT;
    Ownership ownership = Ownership::Owned;
    void destroy() const;  // the handles that are set, in reverse order of creation
  };
  Unique<State> s_;
};

// Color, depth or depth|stencil, from the format.
VkImageAspectFlags aspect_of(VkFormat format);

// Records a layout change of all mips of `image`. The barrier is conservative (all commands, all
// memory accesses on both sides): correct everywhere, a little slower than a hand-tuned one.
void transition_image(VkCommandBuffer cmd, const Image& image, VkImageLayout from, VkImageLayout to);

}  // namespace sonovox::gpu
