// Render targets: framebuffers over target views (swapchain or offscreen), offscreen read-back, PNG.
#include <cstring>

#include "renderer_internal.h"
#include "sonovox/volume/png_stack.h"

namespace sonovox::render {

Result<RenderTarget> RenderTarget::create(gpu::Context& ctx, const Renderer& renderer, std::span<const VkImageView> views,
                                          uint32_t width, uint32_t height) {
  if (views.empty() || width == 0 || height == 0) {
    return fail(ErrorCode::InvalidArgument, "RenderTarget::create: ", views.size(), " views of ", width, "x", height);
  }
  RenderTarget t;
  t.width_ = width;
  t.height_ = height;
  const bool msaa = renderer.samples() != VK_SAMPLE_COUNT_1_BIT;
  if (msaa) {
    auto c = gpu::create_attachment_image(ctx, {.width = width, .height = height, .format = renderer.color_format(),
                                                .usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT,
                                                .samples = renderer.samples(), .debug_name = "msaa colour"});
    if (!c) return c.error();
    t.msaa_color_ = std::move(*c);
  }
  auto d = gpu::create_attachment_image(ctx, {.width = width, .height = height, .format = renderer.depth_format(),
                                              .usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                                              .samples = renderer.samples(), .debug_name = "depth"});
  if (!d) return d.error();
  t.depth_ = std::move(*d);
  for (VkImageView view : views) {
    std::vector<VkImageView> atts;
    if (msaa) atts = {t.msaa_color_.view(), t.depth_.view(), view};
    else atts = {view, t.depth_.view()};
    auto fb = gpu::create_framebuffer(ctx, renderer.render_pass(), atts, width, height);
    if (!fb) return fb.error();
    t.framebuffers_.push_back(std::move(*fb));
  }
  return t;
}

Result<OffscreenTarget> OffscreenTarget::create(gpu::Context& ctx, const Renderer& renderer, uint32_t width,
                                                uint32_t height) {
  OffscreenTarget o;
  auto c = gpu::create_attachment_image(ctx, {.width = width, .height = height, .format = renderer.color_format(),
                                              .usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                              .debug_name = "offscreen colour"});
  if (!c) return c.error();
  o.color_ = std::move(*c);
  const VkImageView view = o.color_.view();
  auto t = RenderTarget::create(ctx, renderer, std::span<const VkImageView>(&view, 1), width, height);
  if (!t) return t.error();
  o.target_ = std::move(*t);
  auto rb = gpu::Buffer::create(ctx, {.size = VkDeviceSize(width) * height * 4, .usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                      .memory = gpu::MemoryKind::HostVisible, .debug_name = "offscreen read-back"});
  if (!rb) return rb.error();
  o.readback_ = std::move(*rb);
  if (ctx.limits().timestamp_valid_bits > 0) {
    auto timer = gpu::TimestampPool::create(ctx, 1);
    if (timer) o.timer_ = std::move(*timer);
  }
  return o;
}

Result<RgbImage> OffscreenTarget::render(gpu::Context& ctx, Renderer& renderer, const Scene& scene, const Camera& camera) {
  return render_timed(ctx, renderer, scene, camera, nullptr);
}

Result<RgbImage> OffscreenTarget::render_timed(gpu::Context& ctx, Renderer& renderer, const Scene& scene,
                                               const Camera& camera, double* gpu_ms) {
  const bool timed = bool(timer_);
  Status st = ctx.submit_and_wait([&](VkCommandBuffer cmd) -> Status {
    uint32_t scope = 0;
    if (timed) {
      timer_.reset(cmd);
      scope = timer_.begin(cmd, "render");
    }
    if (Status s = renderer.record(cmd, target_, 0, scene, camera); !s) return s;
    // The pass leaves the image in TRANSFER_SRC_OPTIMAL (RendererDesc::final_layout).
    gpu::copy_image_to_buffer(cmd, color_, readback_.handle());
    if (timed) timer_.end(cmd, scope);
    return ok_status();
  });
  if (!st) return st.error();
  if (gpu_ms) {
    *gpu_ms = 0.0;
    if (timed) {
      if (auto ms = timer_.milliseconds(0)) *gpu_ms = *ms;
    }
  }
  RgbImage out{width(), height(), std::vector<uint8_t>(size_t(width()) * height() * 3)};
  const uint8_t* src = static_cast<const uint8_t*>(readback_.mapped());
  const bool bgra = renderer.color_format() == VK_FORMAT_B8G8R8A8_UNORM || renderer.color_format() == VK_FORMAT_B8G8R8A8_SRGB;
  for (size_t i = 0; i < size_t(width()) * height(); ++i) {
    out.rgb[3 * i] = src[4 * i + (bgra ? 2 : 0)];
    out.rgb[3 * i + 1] = src[4 * i + 1];
    out.rgb[3 * i + 2] = src[4 * i + (bgra ? 0 : 2)];
  }
  return out;
}

Status write_png(const std::string& path, const RgbImage& image) {
  if (image.rgb.size() != size_t(image.width) * image.height * 3 || image.width == 0) {
    return fail(ErrorCode::InvalidArgument, "write_png(", path, "): ", image.width, "x", image.height, " image with ",
                image.rgb.size(), " bytes");
  }
  return write_png_rgb(path, int(image.width), int(image.height), image.rgb.data());
}

}  // namespace sonovox::render
