// The Renderer: pipelines, textures, descriptor sets and the per-frame recording of the 3D view.
#include "sonovox/render/renderer.h"

#include <algorithm>
#include <cstring>

#include "renderer_internal.h"
#include "render_layout.h"
#include "sonovox/shaders/render_mesh_frag.h"
#include "sonovox/shaders/render_mesh_vert.h"
#include "sonovox/shaders/render_panel_frag.h"
#include "sonovox/shaders/render_panel_vert.h"

namespace sonovox::render {

namespace sh = gpu::shader;
using internal::Texture;

namespace internal {

glm::mat4 plane_model_matrix(const ProbeFrame& f, const FanGeometry& fan, uint32_t w, uint32_t h) {
  const double s = fan.mm_per_px;
  glm::dmat4 m(1.0);
  m[0] = glm::dvec4(f.lateral * (double(w) * s), 0.0);
  m[1] = glm::dvec4(f.beam * (double(h) * s), 0.0);
  m[2] = glm::dvec4(f.elevation, 0.0);
  m[3] = glm::dvec4(f.position_mm + f.lateral * (fan.u0_mm - 0.5 * s) + f.beam * (fan.v0_mm - 0.5 * s), 1.0);
  return glm::mat4(m);
}

glm::vec4 panel_fit(uint32_t iw, uint32_t ih, uint32_t w, uint32_t h) {
  if (iw == 0 || ih == 0 || w == 0 || h == 0) return {1, 1, 0, 0};
  const double ia = double(iw) / ih, ra = double(w) / h;
  return ia > ra ? glm::vec4(1.0f, float(ra / ia), 0, 0) : glm::vec4(float(ia / ra), 1.0f, 0, 0);
}

}  // namespace internal

namespace {

Result<Texture> make_texture(gpu::Context& ctx, uint32_t w, uint32_t h, const char* name) {
  Texture t;
  auto img = gpu::Image::create(ctx, {.width = w, .height = h, .format = VK_FORMAT_R8G8B8A8_UNORM,
                                      .usage = VK_IMAGE_USAGE_SAMPLED_BIT, .debug_name = name});
  if (!img) return img.error();
  auto staging = gpu::Buffer::create(ctx, {.size = VkDeviceSize(w) * h * 4, .usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                           .memory = gpu::MemoryKind::HostVisible, .debug_name = name});
  if (!staging) return staging.error();
  t.image = std::move(*img);
  t.staging = std::move(*staging);
  return t;
}

void record_upload(VkCommandBuffer cmd, Texture& t) {
  if (!t.dirty) return;
  gpu::transition_image(cmd, t.image,
                        t.ever_uploaded ? VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL : VK_IMAGE_LAYOUT_UNDEFINED,
                        VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
  gpu::copy_buffer_to_image(cmd, t.staging.handle(), t.image);
  gpu::transition_image(cmd, t.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  t.dirty = false;
  t.ever_uploaded = true;
}

glm::vec4 rgb(const glm::vec3& c, float a) { return {c, a}; }

}  // namespace

RgbaImage bmode_rgba(const UltrasoundFrame& f) {
  RgbaImage out{f.width, f.height, std::vector<uint8_t>(size_t(f.width) * f.height * 4)};
  for (size_t i = 0; i < size_t(f.width) * f.height; ++i) {
    const uint8_t g = i < f.image.size() ? f.image[i] : 0;
    out.rgba[4 * i] = out.rgba[4 * i + 1] = out.rgba[4 * i + 2] = g;
    out.rgba[4 * i + 3] = i < f.mask.size() ? f.mask[i] : 255;
  }
  return out;
}

RgbaImage label_rgba(const UltrasoundFrame& f, const TissueTable& tissues) {
  RgbaImage out{f.width, f.height, std::vector<uint8_t>(size_t(f.width) * f.height * 4)};
  for (size_t i = 0; i < size_t(f.width) * f.height; ++i) {
    const uint8_t label = i < f.labels.size() ? f.labels[i] : 0;
    std::array<uint8_t, 3> c{255, 0, 255};
    if (const TissueProperties* t = tissues.find(label)) c = t->color_rgb;
    out.rgba[4 * i] = c[0];
    out.rgba[4 * i + 1] = c[1];
    out.rgba[4 * i + 2] = c[2];
    out.rgba[4 * i + 3] = i < f.mask.size() ? f.mask[i] : 255;
  }
  return out;
}

Result<VkDescriptorSet> Renderer::Impl::descriptor_set(const gpu::Buffer& vertices, VkImageView view) {
  const auto key = std::make_pair(vertices.handle(), view);
  if (auto it = sets.find(key); it != sets.end()) return it->second;
  auto set = gpu::allocate_descriptor_set(*ctx, pool.handle(), set_layout.handle());
  if (!set) return set.error();
  VkDescriptorBufferInfo ubo{frame_ubo.handle(), 0, sizeof(sh::RenderFrameUbo)};
  VkDescriptorBufferInfo ssbo{vertices.handle(), 0, VK_WHOLE_SIZE};
  VkDescriptorImageInfo img{sampler.handle(), view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  std::array<VkWriteDescriptorSet, 3> w{};
  for (auto& x : w) x.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
  w[0].dstSet = *set;
  w[0].dstBinding = sh::kRenderBindingFrame;
  w[0].descriptorCount = 1;
  w[0].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
  w[0].pBufferInfo = &ubo;
  w[1] = w[0];
  w[1].dstBinding = sh::kRenderBindingVertices;
  w[1].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  w[1].pBufferInfo = &ssbo;
  w[2] = w[0];
  w[2].dstBinding = sh::kRenderBindingTexture;
  w[2].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  w[2].pBufferInfo = nullptr;
  w[2].pImageInfo = &img;
  vkUpdateDescriptorSets(ctx->device(), uint32_t(w.size()), w.data(), 0, nullptr);
  sets.emplace(key, *set);
  return *set;
}

Result<VkBuffer> Renderer::Impl::index_buffer(const MeshView& mesh) {
  if ((mesh.indices->usage() & VK_BUFFER_USAGE_INDEX_BUFFER_BIT) != 0) return mesh.indices->handle();
  if (auto it = index_copies.find(mesh.indices->handle()); it != index_copies.end()) return it->second.handle();
  auto copy = gpu::Buffer::create(*ctx, {.size = mesh.indices->size(), .usage = VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                                         .debug_name = "index copy"});
  if (!copy) return copy.error();
  const VkBuffer src = mesh.indices->handle(), dst = copy->handle();
  const VkDeviceSize size = mesh.indices->size();
  if (Status s = ctx->submit_and_wait([&](VkCommandBuffer cmd) {
        const VkBufferCopy region{0, 0, size};
        vkCmdCopyBuffer(cmd, src, dst, 1, &region);
      });
      !s) {
    return s.error();
  }
  const VkBuffer handle = copy->handle();
  index_copies.emplace(src, std::move(*copy));
  return handle;
}

void Renderer::Impl::forget_view(VkImageView view) {
  for (auto it = sets.begin(); it != sets.end();) {
    if (it->first.second == view) {
      VkDescriptorSet s = it->second;
      vkFreeDescriptorSets(ctx->device(), pool.handle(), 1, &s);
      it = sets.erase(it);
    } else {
      ++it;
    }
  }
}

Result<Renderer> Renderer::create(gpu::Context& ctx, const RendererDesc& desc) {
  auto im = std::make_unique<Impl>();
  im->ctx = &ctx;
  im->desc = desc;
  im->samples = gpu::supported_sample_count(ctx, desc.samples);
  auto depth = gpu::choose_depth_format(ctx);
  if (!depth) return depth.error();
  im->depth_format = *depth;
  auto pass = gpu::create_render_pass(ctx, {.color_format = desc.color_format, .depth_format = *depth,
                                            .samples = im->samples, .final_layout = desc.final_layout});
  if (!pass) return pass.error();
  im->pass = std::move(*pass);
  const std::array<VkDescriptorSetLayoutBinding, 3> bindings{{
      {sh::kRenderBindingFrame, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1,
       VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, nullptr},
      {sh::kRenderBindingVertices, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr},
      {sh::kRenderBindingTexture, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr},
  }};
  auto layout = gpu::create_descriptor_set_layout(ctx, bindings);
  if (!layout) return layout.error();
  im->set_layout = std::move(*layout);
  constexpr uint32_t kMaxSets = 256;
  const std::array<VkDescriptorPoolSize, 3> sizes{{{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, kMaxSets},
                                                   {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kMaxSets},
                                                   {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, kMaxSets}}};
  auto pool = gpu::create_graphics_descriptor_pool(ctx, kMaxSets, sizes);
  if (!pool) return pool.error();
  im->pool = std::move(*pool);
  auto sampler = gpu::create_sampler(ctx, {});
  if (!sampler) return sampler.error();
  im->sampler = std::move(*sampler);

  struct P { gpu::GraphicsPipeline* out; bool panel; VkCullModeFlags cull; bool test, write; gpu::BlendMode blend; const char* name; };
  for (const P& p : {P{&im->opaque, false, VK_CULL_MODE_BACK_BIT, true, true, gpu::BlendMode::Opaque, "render opaque"},
                     P{&im->blended, false, VK_CULL_MODE_BACK_BIT, true, false, gpu::BlendMode::Alpha, "render see-through"},
                     P{&im->plane, false, VK_CULL_MODE_NONE, true, true, gpu::BlendMode::Opaque, "render plane"},
                     P{&im->plane_overlay, false, VK_CULL_MODE_NONE, false, false, gpu::BlendMode::Alpha, "render plane overlay"},
                     P{&im->panel, true, VK_CULL_MODE_NONE, false, false, gpu::BlendMode::Opaque, "render panel"}}) {
    gpu::GraphicsPipelineDesc d;
    d.vertex_spirv = p.panel ? std::span<const uint32_t>(kRenderPanelVertSpv) : std::span<const uint32_t>(kRenderMeshVertSpv);
    d.fragment_spirv = p.panel ? std::span<const uint32_t>(kRenderPanelFragSpv) : std::span<const uint32_t>(kRenderMeshFragSpv);
    d.set_layouts = {im->set_layout.handle()};
    d.push_constant_size = sizeof(sh::RenderDrawPush);
    d.cull = p.cull;
    d.depth_test = p.test;
    d.depth_write = p.write;
    d.blend = p.blend;
    d.samples = im->samples;
    d.render_pass = im->pass.handle();
    d.debug_name = p.name;
    auto pipe = gpu::create_graphics_pipeline(ctx, d);
    if (!pipe) return pipe.error();
    *p.out = std::move(*pipe);
  }
  auto ubo = gpu::Buffer::create(ctx, {.size = sizeof(sh::RenderFrameUbo), .usage = VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                                       .memory = gpu::MemoryKind::HostVisible, .debug_name = "render frame"});
  if (!ubo) return ubo.error();
  im->frame_ubo = std::move(*ubo);
  // The unit square, texture coordinates in the normal's xy (render_mesh.vert).
  auto quad = GpuMesh::upload(ctx, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},
                              {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {0, 1, 2, 0, 2, 3}, "render quad");
  if (!quad) return quad.error();
  im->quad = std::move(*quad);
  auto white = make_texture(ctx, 1, 1, "render white");
  if (!white) return white.error();
  im->white = std::move(*white);
  std::memset(im->white.staging.mapped(), 255, 4);
  im->white.dirty = true;
  return Renderer(std::move(im));
}

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;
Renderer::~Renderer() = default;

VkRenderPass Renderer::render_pass() const { return impl_->pass.handle(); }
VkSampleCountFlagBits Renderer::samples() const { return impl_->samples; }
VkFormat Renderer::color_format() const { return impl_->desc.color_format; }
VkFormat Renderer::depth_format() const { return impl_->depth_format; }

Status Renderer::set_probe_shape(const ProbeDesc& probe) {
  const internal::ProbeShapeKey key{probe.type, probe.radius_mm, probe.field_of_view_deg, probe.width_mm};
  if (impl_->probe_key && *impl_->probe_key == key) return ok_status();
  const SurfaceMesh m = make_probe_mesh(probe);
  auto gm = GpuMesh::upload(*impl_->ctx, m);
  if (!gm) return gm.error();
  if (impl_->probe.vertex_count() > 0) {
    for (auto it = impl_->sets.begin(); it != impl_->sets.end();) {
      if (it->first.first == impl_->probe.view().vertices->handle()) {
        VkDescriptorSet s = it->second;
        vkFreeDescriptorSets(impl_->ctx->device(), impl_->pool.handle(), 1, &s);
        it = impl_->sets.erase(it);
      } else {
        ++it;
      }
    }
  }
  impl_->probe = std::move(*gm);
  impl_->probe_key = key;
  return ok_status();
}

Status Renderer::set_image(ImageSlot slot, const RgbaImage& image) {
  if (image.width == 0 || image.height == 0 || image.rgba.size() != size_t(image.width) * image.height * 4) {
    return fail(ErrorCode::InvalidArgument, "Renderer::set_image: ", image.width, "x", image.height, " image with ",
                image.rgba.size(), " bytes (need width*height*4 > 0)");
  }
  Texture& t = impl_->slots[size_t(slot)];
  if (!t.image || t.image.extent().width != image.width || t.image.extent().height != image.height) {
    if (t.image) impl_->forget_view(t.image.view());
    auto nt = make_texture(*impl_->ctx, image.width, image.height, slot == ImageSlot::BMode ? "b-mode" : "labels");
    if (!nt) return nt.error();
    t = std::move(*nt);
  }
  std::memcpy(t.staging.mapped(), image.rgba.data(), image.rgba.size());
  t.dirty = true;
  return ok_status();
}

bool Renderer::has_image(ImageSlot slot) const { return bool(impl_->slots[size_t(slot)].image); }

Status Renderer::record(VkCommandBuffer cmd, const RenderTarget& target, uint32_t index, const Scene& scene,
                        const Camera& camera) {
  Impl& im = *impl_;
  if (index >= target.count()) {
    return fail(ErrorCode::InvalidArgument, "Renderer::record: target view ", index, " of ", target.count());
  }
  if (Status s = validate(camera); !s) return s;
  record_upload(cmd, im.white);
  for (Texture& t : im.slots) {
    if (t.image) record_upload(cmd, t);
  }
  Viewport vp = scene.view3d;
  if (vp.width == 0 || vp.height == 0) vp = {0, 0, target.width(), target.height()};

  // Frame uniforms: camera and two lights placed relative to the view (key upper right, fill lower left).
  sh::RenderFrameUbo ubo{};
  ubo.view_proj = view_projection(camera, double(vp.width) / double(vp.height));
  ubo.eye_mm = glm::vec4(glm::vec3(camera.eye_mm), 1.0f);
  const glm::dvec3 fwd = glm::normalize(camera.target_mm - camera.eye_mm);
  const glm::dvec3 right = glm::normalize(glm::cross(fwd, camera.up));
  const glm::dvec3 up = glm::cross(right, fwd);
  ubo.light_dir = glm::vec4(glm::vec3(glm::normalize(-fwd + 0.6 * up + 0.45 * right)), 0.22f);
  ubo.fill_dir = glm::vec4(glm::vec3(glm::normalize(-fwd - 0.3 * up - 0.7 * right)), 0.35f);
  std::memcpy(im.frame_ubo.mapped(), &ubo, sizeof(ubo));

  // Resolve every descriptor set and index buffer before the pass (index copies submit work).
  struct Draw {
    const gpu::GraphicsPipeline* pipe;
    VkDescriptorSet set;
    VkBuffer indices;
    uint32_t count;
    sh::RenderDrawPush push;
  };
  auto make_draw = [&](const gpu::GraphicsPipeline& pipe, const MeshView& mesh, VkImageView view,
                       const glm::mat4& model, const glm::vec4& color, const glm::vec4& params) -> Result<Draw> {
    auto set = im.descriptor_set(*mesh.vertices, view);
    if (!set) return set.error();
    auto ib = im.index_buffer(mesh);
    if (!ib) return ib.error();
    return Draw{&pipe, *set, *ib, mesh.index_count, {model, color, params}};
  };
  const VkImageView white = im.white.image.view();
  const glm::vec4 lit(0.25f, 40.0f, 0.0f, 0.0f), matte(0.08f, 16.0f, 0.0f, 0.0f);
  std::vector<Draw> draws;
  auto add = [&draws](Result<Draw> d) -> Status {
    if (!d) return d.error();
    draws.push_back(*d);
    return ok_status();
  };
  const bool see_through = scene.skin_opacity < 0.999f;
  const bool skin = bool(scene.skin) && scene.skin_opacity > 0.0f;
  if (skin && !see_through) {
    if (Status s = add(make_draw(im.opaque, scene.skin, white, glm::mat4(1.0f), rgb(scene.skin_color, 1.0f), lit)); !s) return s;
  }
  if (see_through || !skin) {
    for (const TissueDraw& t : scene.tissues) {
      if (!t.visible || !t.mesh) continue;
      if (Status s = add(make_draw(im.opaque, t.mesh, white, glm::mat4(1.0f), rgb(t.color, 1.0f), matte)); !s) return s;
    }
  }
  const Texture* plane_tex = nullptr;
  if (scene.probe && scene.plane != PlaneContent::None) {
    const Texture& t = im.slots[scene.plane == PlaneContent::Labels ? 1 : 0];
    if (t.image && t.ever_uploaded) plane_tex = &t;
  }
  if (plane_tex) {
    const glm::mat4 model = internal::plane_model_matrix(*scene.probe, scene.fan, plane_tex->image.extent().width,
                                                         plane_tex->image.extent().height);
    // Behind an opaque skin the plane is shown as an overlay (x-ray), else depth-tested in the body.
    const bool overlay = skin && !see_through;
    if (Status s = add(make_draw(overlay ? im.plane_overlay : im.plane, im.quad.view(), plane_tex->image.view(), model,
                                 glm::vec4(1, 1, 1, overlay ? 0.92f : 1.0f), glm::vec4(0, 1, 1, 0.5f)));
        !s) {
      return s;
    }
  }
  if (scene.probe && im.probe.vertex_count() > 0) {
    if (Status s = add(make_draw(im.opaque, im.probe.view(), white, probe_model_matrix(*scene.probe),
                                 glm::vec4(0.80f, 0.82f, 0.86f, 1.0f), glm::vec4(0.5f, 60.0f, 0, 0)));
        !s) {
      return s;
    }
  }
  if (skin && see_through) {
    if (Status s = add(make_draw(im.blended, scene.skin, white, glm::mat4(1.0f), rgb(scene.skin_color, scene.skin_opacity), lit));
        !s) {
      return s;
    }
  }
  struct PanelDraw {
    ImagePanel panel;
    VkDescriptorSet set;
    glm::vec4 fit;
  };
  std::vector<PanelDraw> panels;
  for (const ImagePanel& p : scene.panels) {
    const Texture& t = im.slots[size_t(p.image)];
    if (!t.image || !t.ever_uploaded || p.width == 0 || p.height == 0) continue;
    auto set = im.descriptor_set(*im.quad.view().vertices, t.image.view());
    if (!set) return set.error();
    panels.push_back({p, *set, internal::panel_fit(t.image.extent().width, t.image.extent().height, p.width, p.height)});
  }

  std::array<VkClearValue, 3> clears{};
  clears[0].color = {{scene.background.r, scene.background.g, scene.background.b, 1.0f}};
  clears[1].depthStencil = {1.0f, 0};
  clears[2].color = clears[0].color;
  VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  begin.renderPass = im.pass.handle();
  begin.framebuffer = target.framebuffer(index);
  begin.renderArea = {{0, 0}, {target.width(), target.height()}};
  begin.clearValueCount = im.samples == VK_SAMPLE_COUNT_1_BIT ? 2 : 3;
  begin.pClearValues = clears.data();
  vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
  gpu::set_viewport(cmd, vp.x, vp.y, vp.width, vp.height);
  const gpu::GraphicsPipeline* bound = nullptr;
  for (const Draw& d : draws) {
    if (d.pipe != bound) {
      d.pipe->bind(cmd);
      bound = d.pipe;
    }
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, d.pipe->layout.handle(), 0, 1, &d.set, 0, nullptr);
    d.pipe->push(cmd, d.push);
    vkCmdBindIndexBuffer(cmd, d.indices, 0, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(cmd, d.count, 1, 0, 0, 0);
  }
  if (!panels.empty()) im.panel.bind(cmd);
  for (const PanelDraw& p : panels) {
    VkClearAttachment clear{VK_IMAGE_ASPECT_COLOR_BIT, 0, {}};
    clear.clearValue.color = {{0.0f, 0.0f, 0.0f, 1.0f}};
    const VkClearRect rect{{{p.panel.x, p.panel.y}, {p.panel.width, p.panel.height}}, 0, 1};
    vkCmdClearAttachments(cmd, 1, &clear, 1, &rect);
    gpu::set_viewport(cmd, p.panel.x, p.panel.y, p.panel.width, p.panel.height);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, im.panel.layout.handle(), 0, 1, &p.set, 0, nullptr);
    sh::RenderDrawPush push{glm::mat4(1.0f), glm::vec4(1.0f), p.fit};
    im.panel.push(cmd, push);
    vkCmdDraw(cmd, 6, 1, 0, 0);
  }
  vkCmdEndRenderPass(cmd);
  return ok_status();
}

}  // namespace sonovox::render
