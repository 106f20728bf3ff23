#pragma once
// Renderer: the 3D view of the scanning scene in Vulkan graphics pipelines — the skin (opaque, or
// see-through to reveal the tissue meshes, each shown or hidden), the probe as a 3D object on the skin,
// the imaging plane textured with the live B-mode fan (or the coloured label slice), and 2D image
// panels. Depth-tested, lit (Lambert key + fill light, Blinn-Phong specular), multisampled (4x where the
// device has it) and resolved. The same record() draws into an offscreen image (headless) or a
// swapchain image (window): only the render target differs.
//
//   auto r = Renderer::create(ctx, {});                           // offscreen: R8G8B8A8, ends TRANSFER_SRC
//   auto target = OffscreenTarget::create(ctx, *r, 800, 600);
//   r->set_image(ImageSlot::BMode, bmode_rgba(frame));
//   Scene s{.skin = skin.view(), .probe = frame.frame, .fan = frame.fan};
//   auto rgb = target->render(ctx, *r, s, camera);               // RgbImage, row 0 at the top
//
// Frames in flight: one. record() writes the frame's uniform buffer at record time, and set_image()
// / set_probe_shape() may recreate objects; call them only when the previous frame has finished.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "sonovox/gpu/gpu.h"
#include "sonovox/gpu/graphics.h"
#include "sonovox/render/camera.h"
#include "sonovox/render/mesh.h"
#include "sonovox/result.h"
#include "sonovox/ultrasound/probe.h"
#include "sonovox/ultrasound/scanner.h"
#include "sonovox/volume/tissue_table.h"

namespace sonovox::render {

struct RgbaImage {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgba;  // row-major, row 0 at the top
};
struct RgbImage {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

// The B-mode image as RGBA: gray, alpha = the fan mask (transparent outside the fan).
RgbaImage bmode_rgba(const UltrasoundFrame& frame);
// The label image in the tissue table's colours, alpha = the fan mask.
RgbaImage label_rgba(const UltrasoundFrame& frame, const TissueTable& tissues);

enum class ImageSlot { BMode = 0, Labels = 1 };
enum class PlaneContent { None, BMode, Labels };

struct TissueDraw {
  MeshView mesh;
  glm::vec3 color{0.8f, 0.3f, 0.3f};  // linear RGB 0..1
  bool visible = true;
};

// A 2D image drawn into a pixel rectangle of the target (the window's B-mode and label panels); the
// image is fitted inside the rectangle, keeping its aspect, on black.
struct ImagePanel {
  ImageSlot image = ImageSlot::BMode;
  int32_t x = 0, y = 0;
  uint32_t width = 0, height = 0;
};

struct Viewport {
  int32_t x = 0, y = 0;
  uint32_t width = 0, height = 0;  // 0: the whole target
};

struct Scene {
  MeshView skin;                              // may be empty
  glm::vec3 skin_color{0.87f, 0.69f, 0.58f};
  float skin_opacity = 1.0f;                  // < 1: see-through (blended, drawn last)
  std::vector<TissueDraw> tissues;            // drawn when visible (meaningful with a see-through skin)
  std::optional<ProbeFrame> probe;            // the probe body at this placement (set_probe_shape)
  PlaneContent plane = PlaneContent::BMode;   // the imaging plane at the probe, textured
  FanGeometry fan;                            // where the image lies in the plane (UltrasoundFrame::fan)
  glm::vec3 background{0.11f, 0.12f, 0.15f};
  Viewport view3d;                            // the 3D view's rectangle
  std::vector<ImagePanel> panels;
};

struct RendererDesc {
  VkFormat color_format = VK_FORMAT_R8G8B8A8_UNORM;
  VkImageLayout final_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;  // of the target after the pass
  VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_4_BIT;  // lowered to what the device supports
};

class RenderTarget;

class Renderer {
 public:
  static Result<Renderer> create(gpu::Context& ctx, const RendererDesc& desc = {});
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  ~Renderer();

  VkRenderPass render_pass() const;
  VkSampleCountFlagBits samples() const;
  VkFormat color_format() const;
  VkFormat depth_format() const;

  // The probe body's shape (kept until the type or geometry changes).
  Status set_probe_shape(const ProbeDesc& probe);
  // The image shown by the plane and panels of `slot`; uploaded by the next record().
  Status set_image(ImageSlot slot, const RgbaImage& image);
  bool has_image(ImageSlot slot) const;

  // Records the frame: image uploads, then one render pass into target view `index`.
  Status record(VkCommandBuffer cmd, const RenderTarget& target, uint32_t index, const Scene& scene,
                const Camera& camera);

  struct Impl;

 private:
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Framebuffers over one or more target views (swapchain images) of one size, sharing the multisampled
// colour and depth attachments.
class RenderTarget {
 public:
  static Result<RenderTarget> create(gpu::Context& ctx, const Renderer& renderer, std::span<const VkImageView> views,
                                     uint32_t width, uint32_t height);
  RenderTarget() = default;
  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  uint32_t count() const { return uint32_t(framebuffers_.size()); }
  VkFramebuffer framebuffer(uint32_t i) const { return framebuffers_.at(i).handle(); }

 private:
  gpu::Image msaa_color_;
  gpu::Image depth_;
  std::vector<gpu::Framebuffer> framebuffers_;
  uint32_t width_ = 0, height_ = 0;
};

// An offscreen colour image with its render target and a read-back buffer (headless rendering).
class OffscreenTarget {
 public:
  static Result<OffscreenTarget> create(gpu::Context& ctx, const Renderer& renderer, uint32_t width, uint32_t height);
  // Records, submits, waits and reads the image back. The renderer must have final_layout TRANSFER_SRC.
  Result<RgbImage> render(gpu::Context& ctx, Renderer& renderer, const Scene& scene, const Camera& camera);
  // The same, returning also the GPU milliseconds of the frame (timestamps; 0 when unavailable).
  Result<RgbImage> render_timed(gpu::Context& ctx, Renderer& renderer, const Scene& scene, const Camera& camera,
                                double* gpu_ms);
  uint32_t width() const { return target_.width(); }
  uint32_t height() const { return target_.height(); }

 private:
  gpu::Image color_;
  RenderTarget target_;
  gpu::Buffer readback_;
  gpu::TimestampPool timer_;
};

// Writes an RGB image as PNG, atomically.
Status write_png(const std::string& path, const RgbImage& image);

}  // namespace sonovox::render
