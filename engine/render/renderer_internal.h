#pragma once
// Private state of the Renderer (engine/render), shared by renderer.cpp and targets.cpp.
#include <map>
#include <utility>

#include "sonovox/render/renderer.h"

namespace sonovox::render::internal {

// A sampled RGBA8 image with its persistent staging buffer; uploaded by the next record() when dirty.
struct Texture {
  gpu::Image image;
  gpu::Buffer staging;
  bool dirty = false;
  bool ever_uploaded = false;
};

// Probe shape parameters that change the probe body's mesh.
struct ProbeShapeKey {
  ProbeType type = ProbeType::Convex;
  double radius_mm = 0, fov_deg = 0, width_mm = 0;
  bool operator==(const ProbeShapeKey&) const = default;
};

// The plane's model matrix: the unit square (x lateral, y beam) onto the image's place in the probe plane.
glm::mat4 plane_model_matrix(const ProbeFrame& frame, const FanGeometry& fan, uint32_t width_px, uint32_t height_px);
// Panel quad scale and offset in NDC so an image of iw x ih fits a w x h panel keeping its aspect.
glm::vec4 panel_fit(uint32_t iw, uint32_t ih, uint32_t w, uint32_t h);

}  // namespace sonovox::render::internal

namespace sonovox::render {

struct Renderer::Impl {
  gpu::Context* ctx = nullptr;
  RendererDesc desc;
  VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
  VkFormat depth_format = VK_FORMAT_UNDEFINED;
  gpu::RenderPass pass;
  gpu::DescriptorSetLayout set_layout;
  gpu::GraphicsDescriptorPool pool;
  gpu::Sampler sampler;
  gpu::GraphicsPipeline opaque, blended, plane, plane_overlay, panel;
  gpu::Buffer frame_ubo;
  GpuMesh quad;
  GpuMesh probe;
  std::optional<internal::ProbeShapeKey> probe_key;
  internal::Texture white;
  std::array<internal::Texture, 2> slots;
  std::map<std::pair<VkBuffer, VkImageView>, VkDescriptorSet> sets;
  std::map<VkBuffer, gpu::Buffer> index_copies;  // index buffers lacking INDEX usage, copied once

  Result<VkDescriptorSet> descriptor_set(const gpu::Buffer& vertices, VkImageView view);
  Result<VkBuffer> index_buffer(const MeshView& mesh);
  void forget_view(VkImageView view);
};

}  // namespace sonovox::render
