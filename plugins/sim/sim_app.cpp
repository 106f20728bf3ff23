// The simulator application's set-up: options, body and replay, window and swapchain targets, the scan
// session with its rig and the display meshes, the renderer, the frame's sync objects and Dear ImGui.
// The frame loop is in sim_frame.cpp, input in sim_input.cpp, the panels in sim_ui.cpp.
#include <algorithm>
#include <array>
#include <iostream>

#include "imgui.h"
#include "imgui_impl_glfw.h"
#include "imgui_impl_vulkan.h"
#include "sim_app_internal.h"
#include "sonovox/exit_status.h"

namespace sonovox::sim {
namespace {

int report(const Error& e) {
  std::cerr << "sonovox sim: " << e.message << "\n";
  return exit_status(e.code);
}

}  // namespace

int run_sim(const SimOptions& o) {
  SimApp app(o);  // on every way out: the device idle and ImGui shut down before the GPU objects go
  if (Status s = app.set_up(); !s) return report(s.error());
  if (Status s = app.run(); !s) return report(s.error());
  return app.finish();
}

SimApp::~SimApp() {
  if (!imgui_ready_) return;
  // The device finishes the frame in flight before any object it uses is destroyed, and ImGui's Vulkan
  // objects go before the window's device.
  vkDeviceWaitIdle(wd_->device);
  ImGui_ImplVulkan_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
}

Status SimApp::set_up() {
  if (Status s = load_inputs(); !s) return s;
  if (Status s = set_up_device(); !s) return s;
  if (Status s = set_up_scene(); !s) return s;
  if (Status s = set_up_sync(); !s) return s;
  return set_up_imgui();
}

// The rig options, the replay and the body: everything that can be refused before a window opens.
Status SimApp::load_inputs() {
  // The built-in phantom brings its own rig; other bodies are posed with --rig; "--rig none": no rig.
  rig_spec_ = o_.rig == "none"                    ? ""
              : !o_.rig.empty()                   ? o_.rig
              : o_.body.rfind("phantom", 0) == 0 ? "phantom" : "";
  rig_options_ = {.pose = o_.pose, .breathing = o_.breathing, .period_s = o_.breath_period_s, .tissues = o_.tissues};
  if (!o_.mapping.empty()) {
    auto m = parse_mapping_mode(o_.mapping);
    if (!m) return m.error();
    rig_options_.mapping = *m;
  }
  if (rig_spec_.empty() && (o_.pose != "rest" || o_.breathing || !o_.mapping.empty())) {
    return fail(ErrorCode::InvalidArgument, "--pose/--breathing/--mapping need --rig RIG for body '", o_.body,
                "' (only the built-in phantom has a default rig)");
  }
  if (!o_.replay.empty()) {
    auto r = load_replay(o_.replay);
    if (!r) return r.error();
    replay_ = std::move(*r);
  }
  auto body = load_body(o_.body);
  if (!body) return body.error();
  body_ = std::move(*body);
  return ok_status();
}

// The window and its device lent to a Context, the swapchain, the renderer and the ImGui pass after it.
Status SimApp::set_up_device() {
  validation_ = gpu::validation_requested_by_env();
  auto wd = create_window_device(o_.width, o_.height, "sonovox sim — " + o_.body, validation_);
  if (!wd) return wd.error();
  wd_ = std::move(*wd);
  const WindowDevice& w = *wd_;
  gpu::BorrowedDevice borrowed{w.instance, w.physical, w.device, w.queue_family, w.queue, {}, validation_};
  auto ctx = gpu::Context::create({.validation = validation_, .borrowed = borrowed});
  if (!ctx) return ctx.error();
  ctx_.emplace(std::move(*ctx));
  auto format = choose_surface_format(w);
  if (!format) return format.error();
  format_ = *format;
  auto sc = create_swapchain(w, format_);
  if (!sc) return sc.error();
  swapchain_ = std::move(*sc);
  const int msaa = o_.msaa > 0 ? o_.msaa : (ctx_->info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 1 : 4);
  auto renderer = render::Renderer::create(*ctx_, {.color_format = format_,
                                                   .final_layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                                                   .samples = VkSampleCountFlagBits(msaa)});
  if (!renderer) return renderer.error();
  renderer_.emplace(std::move(*renderer));
  auto ui_pass = gpu::create_render_pass(*ctx_, {.color_format = format_, .clear_color = false,
                                                 .initial_layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                                                 .final_layout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR});
  if (!ui_pass) return ui_pass.error();
  ui_pass_ = std::move(*ui_pass);
  return build_targets();
}

// The renderer's target and the ImGui framebuffers over the swapchain's images (again after a resize).
Status SimApp::build_targets() {
  std::vector<VkImageView> views;
  for (auto& v : swapchain_.views) views.push_back(v.handle());
  auto t = render::RenderTarget::create(*ctx_, *renderer_, views, swapchain_.extent.width, swapchain_.extent.height);
  if (!t) return t.error();
  target_ = std::move(*t);
  ui_fbs_.clear();
  for (VkImageView v : views) {
    auto fb = gpu::create_framebuffer(*ctx_, ui_pass_.handle(), std::span<const VkImageView>(&v, 1),
                                      swapchain_.extent.width, swapchain_.extent.height);
    if (!fb) return fb.error();
    ui_fbs_.push_back(std::move(*fb));
  }
  return ok_status();
}

// The scan session, the rig and the display meshes; the probe on the body's right flank, the camera on it.
Status SimApp::set_up_scene() {
  auto session = ScanSession::create(*ctx_, body_);  // the rig, when there is one, is attached below
  if (!session) return session.error();
  session_.emplace(std::move(*session));
  // With a rig the 3D view's meshes come from its display body (cut at contacts, owners' weights).
  const DisplayBody* display = nullptr;
  if (!rig_spec_.empty()) {
    auto r = SimRig::create(rig_spec_, *session_, rig_options_);
    if (!r) return r.error();
    rig_ = std::move(*r);
    auto d = rig_->display();
    if (!d) return d.error();
    display = *d;
  }
  auto m = render::BodyScene::create(
      *ctx_, body_, {.tissues = o_.tissues, .skin_triangle_budget = o_.skin_triangles, .display = display});
  if (!m) return m.error();
  meshes_.emplace(std::move(*m));
  if (rig_) {
    if (Status s = rig_->attach(*ctx_, *meshes_); !s) return s;
  }
  probe_ = probe_preset(ProbeType::Convex);
  probe_.lines = 256;
  probe_.samples = 1024;
  const glm::dvec3 lo = meshes_->bbox_min_mm(), hi = meshes_->bbox_max_mm();
  pc_.surface_mm = {hi.x, 0.5 * (lo.y + hi.y) - 0.08 * (hi.y - lo.y), lo.z + 0.58 * (hi.z - lo.z)};
  orbit_.target_mm = {0.5 * (lo.x + hi.x), pc_.surface_mm.y, pc_.surface_mm.z};
  orbit_.distance_mm = 1.1 * (hi.z - lo.z) * 0.6;
  orbit_.yaw_deg = -60;
  orbit_.pitch_deg = 15;
  return ok_status();
}

// One command buffer, its fence and the acquire/render semaphores: one frame in flight.
Status SimApp::set_up_sync() {
  auto pool = gpu::CommandPool::create(*ctx_, false);
  auto fence = gpu::Fence::create(*ctx_, true);
  if (o_.bench) {
    if (auto t = gpu::TimestampPool::create(*ctx_, 2)) frame_timer_ = std::move(*t);
  }
  auto acquired = gpu::create_semaphore(*ctx_);
  auto rendered = gpu::create_semaphore(*ctx_);
  if (!pool || !fence || !acquired || !rendered) return fail(ErrorCode::Internal, "sim: sync objects");
  pool_ = std::move(*pool);
  fence_ = std::move(*fence);
  acquired_ = std::move(*acquired);
  rendered_ = std::move(*rendered);
  auto cmd = pool_.allocate();
  if (!cmd) return cmd.error();
  cmd_ = *cmd;
  return ok_status();
}

// Dear ImGui (Debian's libimgui: GLFW + Vulkan backends, render-pass API of 1.86). The window's user
// pointer leads the scroll and key callbacks to this app.
Status SimApp::set_up_imgui() {
  const std::array<VkDescriptorPoolSize, 1> ui_sizes{{{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16}}};
  auto ui_pool = gpu::create_graphics_descriptor_pool(*ctx_, 16, ui_sizes);
  if (!ui_pool) return ui_pool.error();
  ui_pool_ = std::move(*ui_pool);
  const WindowDevice& w = *wd_;
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForVulkan(w.window, false);
  glfwSetWindowUserPointer(w.window, this);
  glfwSetScrollCallback(w.window, scroll_callback);
  glfwSetKeyCallback(w.window, key_callback);
  glfwSetCharCallback(w.window, ImGui_ImplGlfw_CharCallback);
  glfwSetMouseButtonCallback(w.window, ImGui_ImplGlfw_MouseButtonCallback);
  glfwSetCursorEnterCallback(w.window, ImGui_ImplGlfw_CursorEnterCallback);
  glfwSetWindowFocusCallback(w.window, ImGui_ImplGlfw_WindowFocusCallback);
  ImGui_ImplVulkan_InitInfo ii{};
  ii.Instance = w.instance;
  ii.PhysicalDevice = w.physical;
  ii.Device = w.device;
  ii.QueueFamily = w.queue_family;
  ii.Queue = w.queue;
  ii.DescriptorPool = ui_pool_.handle();
  ii.MinImageCount = 2;
  ii.ImageCount = uint32_t(swapchain_.images.size());
  ii.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  ImGui_ImplVulkan_Init(&ii, ui_pass_.handle());
  imgui_ready_ = true;
  if (Status s = ctx_->submit_and_wait([](VkCommandBuffer c) { ImGui_ImplVulkan_CreateFontsTexture(c); }); !s) {
    return s;
  }
  ImGui_ImplVulkan_DestroyFontUploadObjects();
  return ok_status();
}

// The panels are a third of the window wide, at most half its height.
Layout SimApp::layout() const {
  const uint32_t W = swapchain_.extent.width, H = swapchain_.extent.height;
  return {.width = W, .height = H, .panel_w = std::min(W / 3, H / 2)};
}

}  // namespace sonovox::sim
