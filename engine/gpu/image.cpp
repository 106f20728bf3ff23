// Image: a 2D device-local image with a view, and layout transitions.
#include "sonovox/gpu/image.h"
#include "sonovox/gpu/fault.h"

#include <string>
#include <utility>

#include "sonovox/gpu/context.h"
#include "vk_util.h"

namespace sonovox::gpu {
namespace {

constexpr VkImageUsageFlags kViewUsages =
    VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT |
    VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_INPUT_ATTACHMENT_BIT;

std::string describe(const ImageDesc& d) {
  std::string s = d.debug_name != nullptr ? std::string("'") + d.debug_name + "', " : std::string();
  return s + std::to_string(d.width) + "x" + std::to_string(d.height) + ", format " +
         std::to_string(static_cast<int>(d.format)) + ", " + std::to_string(d.mip_levels) + " mip(s)";
}

}  // namespace

VkImageAspectFlags aspect_of(VkFormat format) {
  switch (format) {
    case VK_FORMAT_D16_UNORM:
    case VK_FORMAT_X8_D24_UNORM_PACK32:
    case VK_FORMAT_D32_SFLOAT:
      return VK_IMAGE_ASPECT_DEPTH_BIT;
    case VK_FORMAT_S8_UINT:
      return VK_IMAGE_ASPECT_STENCIL_BIT;
    case VK_FORMAT_D16_UNORM_S8_UINT:
    case VK_FORMAT_D24_UNORM_S8_UINT:
    case VK_FORMAT_D32_SFLOAT_S8_UINT:
      return VK_IMAGE_ASPECT_DEPTH_BIT | VK_IMAGE_ASPECT_STENCIL_BIT;
    default:
      return VK_IMAGE_ASPECT_COLOR_BIT;
  }
}

Result<Image> Image::create(const Context& ctx, const ImageDesc& desc) {
  if (desc.width == 0 || desc.height == 0 || desc.mip_levels == 0) {
    return fail(ErrorCode::InvalidArgument, "Image::create: empty image (", describe(desc), ")");
  }
  const VkImageUsageFlags usage = desc.usage | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  VkImageFormatProperties fmt{};
  const VkResult supported = vkGetPhysicalDeviceImageFormatProperties(
      ctx.physical_device(), desc.format, VK_IMAGE_TYPE_2D, VK_IMAGE_TILING_OPTIMAL, usage, 0, &fmt);
  if (supported != VK_SUCCESS) {
    return fail(ErrorCode::Unsupported, "Image::create: '", ctx.info().name, "' does not support ",
                describe(desc), " with usage 0x", std::hex, usage, std::dec, " (", vk_result_name(supported), ")");
  }
  if (desc.width > fmt.maxExtent.width || desc.height > fmt.maxExtent.height || desc.mip_levels > fmt.maxMipLevels) {
    return fail(ErrorCode::Unsupported, "Image::create: ", describe(desc), " exceeds the device's ",
                fmt.maxExtent.width, "x", fmt.maxExtent.height, ", ", fmt.maxMipLevels, " mips for this format");
  }

  const VkDevice device = ctx.device();
  Image img;
  img.s_->device = device;
  img.s_->desc = desc;
  img.s_->desc.usage = usage;
  img.s_->aspect = aspect_of(desc.format);

  VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  info.imageType = VK_IMAGE_TYPE_2D;
  info.format = desc.format;
  info.extent = {desc.width, desc.height, 1};
  info.mipLevels = desc.mip_levels;
  info.arrayLayers = 1;
  info.samples = VK_SAMPLE_COUNT_1_BIT;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  SVX_VK_TRY(vkCreateImage(device, &info, nullptr, &img.s_->image), "vkCreateImage (" + describe(desc) + ")");

  VkMemoryRequirements req{};
  vkGetImageMemoryRequirements(device, img.s_->image, &req);
  uint32_t type = find_memory_type(ctx.memory_properties(), req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0);
  if (type == UINT32_MAX) type = find_memory_type(ctx.memory_properties(), req.memoryTypeBits, 0, 0);
  if (type == UINT32_MAX) {
    return fail(ErrorCode::Unsupported, "Image::create: no memory type for ", describe(desc));
  }
  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = type;
  SVX_VK_TRY(allocate_memory(device, &alloc, &img.s_->memory, desc.debug_name), "vkAllocateMemory (" + describe(desc) + ")");
  SVX_VK_TRY(vkBindImageMemory(device, img.s_->image, img.s_->memory, 0), "vkBindImageMemory");

  if ((usage & kViewUsages) != 0) {
    VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view.image = img.s_->image;
    view.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view.format = desc.format;
    view.subresourceRange = {img.s_->aspect, 0, desc.mip_levels, 0, 1};
    SVX_VK_TRY(vkCreateImageView(device, &view, nullptr, &img.s_->view), "vkCreateImageView (" + describe(desc) + ")");
  }
  ctx.set_debug_name(VK_OBJECT_TYPE_IMAGE, reinterpret_cast<uint64_t>(img.s_->image), desc.debug_name);
  ctx.set_debug_name(VK_OBJECT_TYPE_IMAGE_VIEW, reinterpret_cast<uint64_t>(img.s_->view), desc.debug_name);
  return img;
}

Image Image::wrap(VkDevice device, VkImage image, VkImageView view, VkDeviceMemory memory, const ImageDesc& desc,
                  Ownership ownership) {
  Image img;
  img.s_ = Unique<State>(State{device, image, view, memory, desc, aspect_of(desc.format), ownership});
  return img;
}

void Image::State::destroy() const {
  if (view != VK_NULL_HANDLE) vkDestroyImageView(device, view, nullptr);
  if (image != VK_NULL_HANDLE) vkDestroyImage(device, image, nullptr);
  if (memory != VK_NULL_HANDLE) vkFreeMemory(device, memory, nullptr);
}

Image::Released Image::release() {
  const State s = s_.release();
  return {s.image, s.view, s.memory};
}

void transition_image(VkCommandBuffer cmd, const Image& image, VkImageLayout from, VkImageLayout to) {
  VkImageMemoryBarrier barrier{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  barrier.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  barrier.oldLayout = from;
  barrier.newLayout = to;
  barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.image = image.handle();
  barrier.subresourceRange = {image.aspect(), 0, image.mip_levels(), 0, 1};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr, 0,
                       nullptr, 1, &barrier);
}

}  // namespace sonovox::gpu
