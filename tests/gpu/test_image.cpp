// Image: create with memory and view, clear on the GPU, copy to a buffer, check every texel.
#include <cstdint>
#include <vector>

#include <catch2/catch_test_macros.hpp>

#include "gpu_test_util.h"

namespace sg = sonovox::gpu;
using sg::test::make_test_context;

TEST_CASE("a 2D image clears and copies out texel-exact", "[vulkan][image]") {
  auto ctx = make_test_context();
  const uint32_t w = 37, h = 23;  // odd sizes: row pitch must not be assumed
  auto img = SVX_REQUIRE_OK(sg::Image::create(ctx, {.width = w, .height = h, .format = VK_FORMAT_R8G8B8A8_UNORM,
                                                    .usage = VK_IMAGE_USAGE_STORAGE_BIT, .debug_name = "clear"}));
  REQUIRE(img.view() != VK_NULL_HANDLE);
  CHECK(img.extent().width == w);
  CHECK(img.aspect() == VK_IMAGE_ASPECT_COLOR_BIT);
  CHECK((img.usage() & VK_IMAGE_USAGE_TRANSFER_SRC_BIT) != 0);

  auto out = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = w * h * 4ull, .usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                                     .memory = sg::MemoryKind::HostVisible}));
  SVX_REQUIRE_OK(ctx.submit_and_wait([&](VkCommandBuffer cmd) {
    sg::transition_image(cmd, img, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    VkClearColorValue color{};
    color.float32[0] = 1.0f;   // 255
    color.float32[1] = 0.0f;   // 0
    color.float32[2] = 0.2f;   // 51 (0.2 * 255 = 51: no rounding tie)
    color.float32[3] = 1.0f;   // 255
    const VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdClearColorImage(cmd, img.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &color, 1, &range);
    sg::transition_image(cmd, img, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {w, h, 1};
    vkCmdCopyImageToBuffer(cmd, img.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, out.handle(), 1, &copy);
  }));
  const auto texels = out.mapped_span<uint32_t>();
  REQUIRE(texels.size() == w * h);
  const uint32_t expected = 255u | (0u << 8) | (51u << 16) | (255u << 24);  // RGBA bytes, little-endian
  for (size_t i = 0; i < texels.size(); ++i) {
    if (texels[i] != expected) FAIL("texel " << i << " is 0x" << std::hex << texels[i]);
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("images refuse impossible sizes and move cleanly", "[vulkan][image]") {
  auto ctx = make_test_context();
  auto huge = sg::Image::create(ctx, {.width = 1u << 20, .height = 4, .usage = VK_IMAGE_USAGE_SAMPLED_BIT});
  REQUIRE_FALSE(huge.ok());
  CHECK(huge.error().code == sonovox::ErrorCode::Unsupported);
  CHECK(sg::Image::create(ctx, {.width = 0, .height = 4}).error().code == sonovox::ErrorCode::InvalidArgument);

  auto a = SVX_REQUIRE_OK(sg::Image::create(ctx, {.width = 8, .height = 8, .usage = VK_IMAGE_USAGE_SAMPLED_BIT}));
  const VkImage handle = a.handle();
  sg::Image b = std::move(a);
  CHECK_FALSE(a);  // NOLINT(bugprone-use-after-move)
  CHECK(b.handle() == handle);
  // Transfer-only usage allows no view; the image is still usable.
  auto no_view = SVX_REQUIRE_OK(sg::Image::create(ctx, {.width = 8, .height = 8, .usage = VK_IMAGE_USAGE_TRANSFER_DST_BIT}));
  CHECK(no_view.view() == VK_NULL_HANDLE);
  const sg::Image::Released raw = b.release();
  vkDestroyImageView(ctx.device(), raw.view, nullptr);
  vkDestroyImage(ctx.device(), raw.image, nullptr);
  vkFreeMemory(ctx.device(), raw.memory, nullptr);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}
