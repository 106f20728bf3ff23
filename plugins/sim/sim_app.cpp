// The simulator's frame loop: scan, render the 3D view and panels, ImGui controls, present.
#include "sim_app.h"
#include "sonovox/exit_status.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <map>
#include <set>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "imgui.h"
#include "imgui_impl_glfw.h"
#include "imgui_impl_vulkan.h"
#include "sim_replay.h"
#include "sim_rig.h"
#include "sim_window.h"
#include "sonovox/render/body_scene.h"
#include "sonovox/render/renderer.h"
#include "sonovox/ultrasound/scanner.h"
#include "sonovox/volume/body.h"

namespace sonovox::sim {
namespace {

int report(const Error& e) {
  std::cerr << "sonovox sim: " << e.message << "\n";
  return exit_status(e.code);
}

glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& axis, double deg) {
  return glm::dvec3(glm::rotate(glm::dmat4(1.0), glm::radians(deg), axis) * glm::dvec4(v, 0.0));
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The probe as a sonographer moves it: a contact point on the skin, beam and lateral axes, push depth.
struct ProbeControl {
  glm::dvec3 surface_mm{0.0};
  glm::dvec3 beam{-1, 0, 0};
  glm::dvec3 lateral{0, 0, 1};
  double push_mm = 0.0;
  // On the skin: the rest skin, or the posed skin through the rig's mapper.
  ProbePlacement placement(const LabelVolume& body, const SimRig* rig) {
    lateral = glm::normalize(lateral - beam * glm::dot(lateral, beam));
    ProbePlacement from{.position_mm = surface_mm - beam * 80.0, .beam = beam, .lateral = lateral};
    auto s = rig ? rig->snap(from, 400.0) : snap_to_skin(body, from, 400.0);
    if (s) surface_mm = s->position_mm;  // stays on the skin
    return {.position_mm = surface_mm + beam * push_mm, .beam = beam, .lateral = lateral};
  }
  glm::dvec3 elevation() const { return glm::normalize(glm::cross(lateral, beam)); }
};

struct Input {
  std::set<std::string> held;  // replay + keyboard
  double mx = 0, my = 0, last_mx = 0, last_my = 0, scroll = 0;
  bool buttons[3] = {false, false, false};
};

const std::map<std::string, int> kGlfwKeys = {
    {"W", GLFW_KEY_W}, {"A", GLFW_KEY_A}, {"S", GLFW_KEY_S}, {"D", GLFW_KEY_D}, {"Q", GLFW_KEY_Q},
    {"E", GLFW_KEY_E}, {"R", GLFW_KEY_R}, {"F", GLFW_KEY_F}, {"T", GLFW_KEY_T}, {"G", GLFW_KEY_G},
    {"Z", GLFW_KEY_Z}, {"X", GLFW_KEY_X}, {"LEFT", GLFW_KEY_LEFT}, {"RIGHT", GLFW_KEY_RIGHT},
    {"UP", GLFW_KEY_UP}, {"DOWN", GLFW_KEY_DOWN}, {"SHIFT", GLFW_KEY_LEFT_SHIFT}, {"CTRL", GLFW_KEY_LEFT_CONTROL}};

double g_scroll = 0.0;
bool g_breath_toggle = false;
void scroll_cb(GLFWwindow* w, double dx, double dy) {
  ImGui_ImplGlfw_ScrollCallback(w, dx, dy);
  if (!ImGui::GetIO().WantCaptureMouse) g_scroll += dy;
}
void key_cb(GLFWwindow* w, int key, int sc, int action, int mods) {
  ImGui_ImplGlfw_KeyCallback(w, key, sc, action, mods);
  if (key == GLFW_KEY_B && action == GLFW_PRESS && !ImGui::GetIO().WantCaptureKeyboard) g_breath_toggle = true;
}

}  // namespace

int run_sim(const SimOptions& o) {
  // The built-in phantom brings its own rig; other bodies are posed with --rig; "--rig none": no rig.
  const std::string rig_spec = o.rig == "none"     ? ""
                               : !o.rig.empty()    ? o.rig
                               : o.body.rfind("phantom", 0) == 0 ? "phantom" : "";
  SimRigOptions rig_options{.pose = o.pose, .breathing = o.breathing, .period_s = o.breath_period_s,
                            .tissues = o.tissues};
  if (!o.mapping.empty()) {
    auto m = parse_mapping_mode(o.mapping);
    if (!m) return report(m.error());
    rig_options.mapping = *m;
  }
  if (rig_spec.empty() && (o.pose != "rest" || o.breathing || !o.mapping.empty())) {
    return report(fail(ErrorCode::InvalidArgument, "--pose/--breathing/--mapping need --rig RIG for body '", o.body,
                       "' (only the built-in phantom has a default rig)"));
  }
  std::vector<ReplayEvent> replay;
  if (!o.replay.empty()) {
    auto r = load_replay(o.replay);
    if (!r) return report(r.error());
    replay = std::move(*r);
  }
  auto body = load_body(o.body);
  if (!body) return report(body.error());
  const bool validation = gpu::validation_requested_by_env();
  auto wd = create_window_device(o.width, o.height, "sonovox sim — " + o.body, validation);
  if (!wd) return report(wd.error());
  WindowDevice& w = **wd;
  int rc = 0;
  {
    gpu::BorrowedDevice borrowed{w.instance, w.physical, w.device, w.queue_family, w.queue, {}, validation};
    auto ctx_r = gpu::Context::create({.validation = validation, .borrowed = borrowed});
    if (!ctx_r) return report(ctx_r.error());
    gpu::Context& ctx = *ctx_r;
    auto format = choose_surface_format(w);
    if (!format) return report(format.error());
    auto sc = create_swapchain(w, *format);
    if (!sc) return report(sc.error());
    Swapchain swapchain = std::move(*sc);
    const int msaa = o.msaa > 0 ? o.msaa : (ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 1 : 4);
    auto renderer = render::Renderer::create(ctx, {.color_format = *format,
                                                   .final_layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                                                   .samples = VkSampleCountFlagBits(msaa)});
    if (!renderer) return report(renderer.error());
    auto ui_pass = gpu::create_render_pass(ctx, {.color_format = *format, .clear_color = false,
                                                 .initial_layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                                                 .final_layout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR});
    if (!ui_pass) return report(ui_pass.error());
    render::RenderTarget target;
    std::vector<gpu::Framebuffer> ui_fbs;
    auto build_targets = [&]() -> Status {
      std::vector<VkImageView> views;
      for (auto& v : swapchain.views) views.push_back(v.handle());
      auto t = render::RenderTarget::create(ctx, *renderer, views, swapchain.extent.width, swapchain.extent.height);
      if (!t) return t.error();
      target = std::move(*t);
      ui_fbs.clear();
      for (VkImageView v : views) {
        auto fb = gpu::create_framebuffer(ctx, ui_pass->handle(), std::span<const VkImageView>(&v, 1),
                                          swapchain.extent.width, swapchain.extent.height);
        if (!fb) return fb.error();
        ui_fbs.push_back(std::move(*fb));
      }
      return ok_status();
    };
    if (Status s = build_targets(); !s) return report(s.error());

    auto meshes = render::BodyScene::create(ctx, *body, {.tissues = o.tissues, .skin_triangle_budget = o.skin_triangles});
    if (!meshes) return report(meshes.error());
    auto scanner = Scanner::create(ctx, *body);
    if (!scanner) return report(scanner.error());
    std::unique_ptr<SimRig> rig;
    if (!rig_spec.empty()) {
      auto r = SimRig::create(ctx, *body, *meshes, rig_spec, *scanner, rig_options);
      if (!r) return report(r.error());
      rig = std::move(*r);
    }
    auto pool = gpu::CommandPool::create(ctx, false);
    auto fence = gpu::Fence::create(ctx, true);
    // --bench: GPU timestamps of the frame's draw (3D view + panels) and its ImGui pass.
    gpu::TimestampPool frame_timer;
    if (o.bench) {
      if (auto t = gpu::TimestampPool::create(ctx, 2)) frame_timer = std::move(*t);
    }
    auto acquired = gpu::create_semaphore(ctx);
    auto rendered = gpu::create_semaphore(ctx);
    if (!pool || !fence || !acquired || !rendered) return report(fail(ErrorCode::Internal, "sim: sync objects"));
    auto cmd_r = pool->allocate();
    if (!cmd_r) return report(cmd_r.error());
    const VkCommandBuffer cmd = *cmd_r;

    // Dear ImGui (Debian's libimgui: GLFW + Vulkan backends, render-pass API of 1.86).
    const std::array<VkDescriptorPoolSize, 1> ui_sizes{{{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16}}};
    auto ui_pool = gpu::create_graphics_descriptor_pool(ctx, 16, ui_sizes);
    if (!ui_pool) return report(ui_pool.error());
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForVulkan(w.window, false);
    glfwSetScrollCallback(w.window, scroll_cb);
    glfwSetKeyCallback(w.window, key_cb);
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
    ii.DescriptorPool = ui_pool->handle();
    ii.MinImageCount = 2;
    ii.ImageCount = uint32_t(swapchain.images.size());
    ii.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    ImGui_ImplVulkan_Init(&ii, ui_pass->handle());
    gpu::Buffer shot_buffer;  // screenshots' readback (declared before the teardown below)
    // On every way out of this block, error returns included: the device finishes the frame in flight
    // before any object it uses is destroyed, and ImGui's Vulkan objects go before the window's device.
    struct Teardown {
      VkDevice device;
      ~Teardown() {
        vkDeviceWaitIdle(device);
        ImGui_ImplVulkan_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
      }
    } teardown{w.device};
    if (Status s = ctx.submit_and_wait([](VkCommandBuffer c) { ImGui_ImplVulkan_CreateFontsTexture(c); }); !s) {
      return report(s.error());
    }
    ImGui_ImplVulkan_DestroyFontUploadObjects();

    // Scene state.
    ProbeDesc probe = probe_preset(ProbeType::Convex);
    probe.lines = 256;
    probe.samples = 1024;
    ProbeControl pc;
    const glm::dvec3 lo = meshes->bbox_min_mm(), hi = meshes->bbox_max_mm();
    pc.surface_mm = {hi.x, 0.5 * (lo.y + hi.y) - 0.08 * (hi.y - lo.y), lo.z + 0.58 * (hi.z - lo.z)};
    render::OrbitCamera orbit;
    orbit.target_mm = {0.5 * (lo.x + hi.x), pc.surface_mm.y, pc.surface_mm.z};
    orbit.distance_mm = 1.1 * (hi.z - lo.z) * 0.6;
    orbit.yaw_deg = -60;
    orbit.pitch_deg = 15;
    float skin_opacity = 0.35f;
    int plane_mode = 1;  // 0 none, 1 b-mode, 2 labels
    std::string status_line, scan_error, logged_error;
    int probe_type = 0;
    std::vector<double> frame_ms, scan_ms, render_ms, rig_ms;
    auto last_tick = std::chrono::steady_clock::now();
    bool dragging_probe = false;
    std::vector<StageTime> last_stages;
    Input in;
    size_t next_event = 0;
    bool quit = false;
    double last_frame_ms = 0, last_scan_ms = 0, last_render_ms = 0, last_rig_ms = 0, last_place_ms = 0;
    std::vector<double> place_ms;
    std::map<std::string, std::vector<double>> stage_ms;
    std::map<std::string, std::vector<double>> part_ms;  // the render + present time, by part
    std::optional<UltrasoundFrame> last_frame;

    for (int frame = 0; !quit && !glfwWindowShouldClose(w.window); ++frame) {
      const auto t0 = std::chrono::steady_clock::now();
      glfwPollEvents();
      std::vector<std::string> shots;
      std::set<std::string> pressed_once;
      while (next_event < replay.size() && replay[next_event].frame <= frame) {
        const ReplayEvent& e = replay[next_event++];
        if (e.type == "key_down") in.held.insert(e.name);
        else if (e.type == "key_up") in.held.erase(e.name);
        else if (e.type == "key") pressed_once.insert(e.name);
        else if (e.type == "mouse") { in.mx = e.x; in.my = e.y; }
        else if (e.type == "button") in.buttons[e.button] = e.name == "down";
        else if (e.type == "scroll") in.scroll += e.y;
        else if (e.type == "screenshot") shots.push_back(e.name);
        else if (e.type == "pose" || e.type == "mapping" || e.type == "breath_period") {
          if (!rig) {
            status_line = "replay line " + std::to_string(e.line) + ": '" + e.type + "' needs a rig";
          } else if (e.type == "pose") {
            if (Status st = rig->select_pose(e.name); !st) status_line = st.error().message;
          } else if (e.type == "mapping") {
            auto m = parse_mapping_mode(e.name);
            if (m) (void)rig->set_mapping(*m);
            else status_line = m.error().message;
          } else {
            rig->set_period(e.x);
          }
        }
        else if (e.type == "quit") quit = true;
      }
      if (o.frames > 0 && frame == o.frames - 1) {
        if (!o.screenshot.empty()) shots.push_back(o.screenshot);
        quit = true;
      }
      // Live input (when ImGui does not want it).
      const ImGuiIO& io = ImGui::GetIO();
      std::set<std::string> keys = in.held;
      keys.insert(pressed_once.begin(), pressed_once.end());
      if (!io.WantCaptureKeyboard) {
        for (const auto& [name, k] : kGlfwKeys) {
          if (glfwGetKey(w.window, k) == GLFW_PRESS) keys.insert(name);
        }
      }
      if (g_breath_toggle || pressed_once.count("B")) {
        g_breath_toggle = false;
        if (rig) rig->toggle_breathing();
        else status_line = "breathing needs a rig: start with --rig RIG.gltf";
      }
      double cx = in.mx, cy = in.my;
      bool lb = in.buttons[0], rb = in.buttons[1], mb = in.buttons[2];
      if (replay.empty() && !io.WantCaptureMouse) {
        glfwGetCursorPos(w.window, &cx, &cy);
        lb = glfwGetMouseButton(w.window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
        rb = glfwGetMouseButton(w.window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
        mb = glfwGetMouseButton(w.window, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
      }
      // CTRL + left drag on the 3D view: the probe slides to the skin point under the cursor (the first
      // body point along the camera ray), keeping its orientation.
      {
        const uint32_t W = swapchain.extent.width, H = swapchain.extent.height;
        const uint32_t view_w = W - std::min(W / 3, H / 2);
        dragging_probe = lb && keys.count("CTRL") && cx >= 0 && cx < view_w && cy >= 0 && cy < H;
        if (dragging_probe) {
          const glm::mat4 inv = glm::inverse(render::view_projection(orbit.camera(), double(view_w) / double(H)));
          const float ndc_x = float(2.0 * (cx + 0.5) / view_w - 1.0), ndc_y = float(2.0 * (cy + 0.5) / H - 1.0);
          glm::vec4 a = inv * glm::vec4(ndc_x, ndc_y, 0.0f, 1.0f), b = inv * glm::vec4(ndc_x, ndc_y, 1.0f, 1.0f);
          const glm::dvec3 near_pt = glm::dvec3(a) / double(a.w), far_pt = glm::dvec3(b) / double(b.w);
          const glm::dvec3 dir = glm::normalize(far_pt - near_pt);
          const glm::dvec3 side = std::abs(dir.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
          const ProbePlacement ray{.position_mm = near_pt, .beam = dir, .lateral = glm::normalize(glm::cross(dir, side))};
          auto hit = rig ? rig->snap(ray, 5000.0) : snap_to_skin(*body, ray, 5000.0);
          if (hit) pc.surface_mm = hit->position_mm;
        }
      }
      const double dx = cx - in.last_mx, dy = cy - in.last_my;
      in.last_mx = cx;
      in.last_my = cy;
      if (rb) orbit.orbit(-0.3 * dx, 0.3 * dy);
      if (mb) orbit.pan(-orbit.distance_mm * 0.0015 * dx, orbit.distance_mm * 0.0015 * dy);
      const double wheel = in.scroll + g_scroll;
      in.scroll = g_scroll = 0;
      if (wheel != 0) orbit.zoom(std::pow(0.9, wheel));
      // Probe motions: slide (WASD / arrows), rotate about the beam (Q/E), rock in plane (R/F),
      // fan out of plane (T/G), push (Z deeper / X shallower). SHIFT: finer steps.
      const double step = keys.count("SHIFT") ? 0.5 : 2.0, ang = keys.count("SHIFT") ? 0.5 : 2.0;
      const glm::dvec3 elev = pc.elevation();
      if (keys.count("A") || keys.count("LEFT")) pc.surface_mm -= pc.lateral * step;
      if (keys.count("D") || keys.count("RIGHT")) pc.surface_mm += pc.lateral * step;
      if (keys.count("W") || keys.count("UP")) pc.surface_mm += elev * step;
      if (keys.count("S") || keys.count("DOWN")) pc.surface_mm -= elev * step;
      if (keys.count("Q")) pc.lateral = rotate(pc.lateral, pc.beam, ang);
      if (keys.count("E")) pc.lateral = rotate(pc.lateral, pc.beam, -ang);
      if (keys.count("R") || keys.count("F")) {
        const double a = keys.count("R") ? ang : -ang;
        pc.beam = rotate(pc.beam, elev, a);
        pc.lateral = rotate(pc.lateral, elev, a);
      }
      if (keys.count("T") || keys.count("G")) pc.beam = rotate(pc.beam, pc.lateral, keys.count("T") ? ang : -ang);
      if (keys.count("Z")) pc.push_mm = std::min(pc.push_mm + 0.5, 30.0);
      if (keys.count("X")) pc.push_mm = std::max(pc.push_mm - 0.5, 0.0);

      // Swapchain out of date / resized: rebuild.
      int fw = 0, fh = 0;
      glfwGetFramebufferSize(w.window, &fw, &fh);
      if (fw > 0 && fh > 0 && (uint32_t(fw) != swapchain.extent.width || uint32_t(fh) != swapchain.extent.height)) {
        vkDeviceWaitIdle(w.device);
        auto ns = create_swapchain(w, *format, swapchain.handle);
        if (!ns) return report(ns.error());
        swapchain = std::move(*ns);
        if (Status s = build_targets(); !s) return report(s.error());
      }

      // The posed, breathing body: breathing advances with time (1/30 s per frame under a replay, so a
      // replay gives the same frames at any speed); a change re-poses and rebuilds the mapping.
      (void)fence->wait();
      const auto now = std::chrono::steady_clock::now();
      const double dt = replay.empty() ? std::chrono::duration<double>(now - last_tick).count() : 1.0 / 30.0;
      last_tick = now;
      const auto t_rig = std::chrono::steady_clock::now();
      if (rig) rig->advance(dt);
      // Ultrasound frame of this placement.
      const auto t1 = std::chrono::steady_clock::now();
      const ProbePlacement at = pc.placement(*body, rig.get());
      const auto t_placed = std::chrono::steady_clock::now();
      // Layout: 3D view on the left, B-mode (top) and label slice (bottom) panels on the right. The scan
      // is converted at the B-mode panel's size, so it is shown pixel for pixel (not resampled).
      const uint32_t W = swapchain.extent.width, H = swapchain.extent.height;
      const uint32_t pw = std::min(W / 3, H / 2);
      probe.image_width = o.scan_width > 0 ? uint32_t(o.scan_width) : std::clamp(pw, 16u, kMaxImageSide);
      probe.image_height = o.scan_height > 0 ? uint32_t(o.scan_height) : std::clamp(H / 2, 16u, kMaxImageSide);
      auto us = scanner->scan(probe, at, {.read_envelope = false});
      if (us) {
        scan_error.clear();
        last_stages = us->stages;
        last_frame = std::move(*us);
        Status st = renderer->set_probe_shape(probe);
        if (st) st = renderer->set_image(render::ImageSlot::BMode, render::bmode_rgba(*last_frame));
        if (st) st = renderer->set_image(render::ImageSlot::Labels, render::label_rgba(*last_frame, body->tissues()));
        if (!st) scan_error = "display: " + st.error().message;
      } else {
        scan_error = "scan: " + us.error().message;  // keeps showing the last good frame
      }
      if (scan_error != logged_error) {  // the window shows it; the log gets each new one once
        if (!scan_error.empty()) std::cerr << "sonovox sim: frame " << frame << ": " << scan_error << "\n";
        logged_error = scan_error;
      }
      const auto t2 = std::chrono::steady_clock::now();

      render::Scene scene;
      if (rig) rig->fill(*meshes, scene);
      else meshes->fill(scene);
      scene.skin_opacity = skin_opacity;
      if (last_frame) {
        scene.probe = last_frame->frame;
        scene.fan = last_frame->fan;
      }
      scene.plane = plane_mode == 0 ? render::PlaneContent::None
                    : plane_mode == 1 ? render::PlaneContent::BMode : render::PlaneContent::Labels;
      scene.view3d = {0, 0, W - pw, H};
      scene.panels = {{render::ImageSlot::BMode, int32_t(W - pw), 0, pw, H / 2},
                      {render::ImageSlot::Labels, int32_t(W - pw), int32_t(H / 2), pw, H - H / 2}};

      // ImGui: controls and readouts.
      ImGui_ImplVulkan_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_Once);
      ImGui::SetNextWindowSize(ImVec2(300, float(H) - 16), ImGuiCond_Once);
      ImGui::Begin("sonovox");
      ImGui::Text("frame %.1f ms  scan %.1f ms  render %.1f ms", last_frame_ms, last_scan_ms, last_render_ms);
      ImGui::Text("pose+map %.1f ms  probe on skin %.1f ms", last_rig_ms, last_place_ms);
      if (!scan_error.empty() || (rig && !rig->error().empty())) {
        const std::string msg = scan_error.empty() ? rig->error() : scan_error;
        ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.4f, 0.35f, 1.0f));
        ImGui::TextWrapped("%s", msg.c_str());
        ImGui::PopStyleColor();
      }
      if (ImGui::CollapsingHeader("GPU ms per stage")) {
        for (const StageTime& s : last_stages) ImGui::Text("%-12s %6.2f", s.stage.c_str(), s.gpu_ms);
      }
      if (ImGui::CollapsingHeader("Probe", ImGuiTreeNodeFlags_DefaultOpen)) {
        const char* types[] = {"convex", "linear", "phased"};
        if (ImGui::Combo("type", &probe_type, types, 3)) {
          ProbeDesc p = probe_preset(ProbeType(probe_type));
          p.lines = probe.lines;
          p.samples = probe.samples;
          probe = p;
        }
        float depth = float(probe.depth_mm), gain = float(probe.gain_db), freq = float(probe.frequency_mhz),
              dr = float(probe.dynamic_range_db);
        if (ImGui::SliderFloat("depth mm", &depth, 20, 250)) probe.depth_mm = depth;
        if (ImGui::SliderFloat("gain dB", &gain, -30, 30)) probe.gain_db = gain;
        if (ImGui::SliderFloat("frequency MHz", &freq, 1, 15)) probe.frequency_mhz = freq;
        if (ImGui::SliderFloat("dyn. range dB", &dr, 20, 100)) probe.dynamic_range_db = dr;
        for (int b = 0; b < 8; ++b) {
          float t = float(probe.tgc_db[b]);
          const std::string label = "TGC " + std::to_string(b + 1);
          if (ImGui::SliderFloat(label.c_str(), &t, -20, 80)) probe.tgc_db[b] = t;
        }
        float push = float(pc.push_mm);
        if (ImGui::SliderFloat("push mm", &push, 0, 30)) pc.push_mm = push;
        ImGui::TextWrapped("WASD/arrows slide, Q/E rotate, R/F rock, T/G fan, Z/X push, SHIFT fine");
      }
      if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) {
        ImGui::SliderFloat("skin opacity", &skin_opacity, 0, 1);
        ImGui::Combo("plane", &plane_mode, "none\0b-mode\0labels\0");
        ImGui::TextWrapped("right drag orbit, middle drag pan, wheel zoom, CTRL + left drag slides the probe");
        if (ImGui::TreeNode("tissue layers")) {
          for (auto& l : meshes->layers()) ImGui::Checkbox(l.name.c_str(), &l.visible);
          ImGui::TreePop();
        }
      }
      if (ImGui::CollapsingHeader("Body", ImGuiTreeNodeFlags_DefaultOpen)) {
        if (rig) rig->draw_ui();
        else ImGui::TextWrapped("no rig: start with --rig RIG.gltf to pose the body and breathe (B)");
      }
      if (!status_line.empty()) ImGui::TextWrapped("%s", status_line.c_str());
      ImGui::End();
      ImGui::Render();
      const auto t_ui = std::chrono::steady_clock::now();

      uint32_t index = 0;
      VkResult ar = vkAcquireNextImageKHR(w.device, swapchain.handle, UINT64_MAX, acquired->handle(), VK_NULL_HANDLE, &index);
      if (ar == VK_ERROR_OUT_OF_DATE_KHR) continue;
      const auto t_acquired = std::chrono::steady_clock::now();
      (void)fence->reset();
      vkResetCommandBuffer(cmd, 0);
      VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
      vkBeginCommandBuffer(cmd, &bi);
      if (frame_timer) frame_timer.reset(cmd);
      const uint32_t draw_scope = frame_timer ? frame_timer.begin(cmd, "draw") : 0;
      if (rig) {
        if (Status s = rig->record_skin(cmd); !s) return report(s.error());
      }
      if (Status s = renderer->record(cmd, target, index, scene, orbit.camera()); !s) return report(s.error());
      if (frame_timer) frame_timer.end(cmd, draw_scope);
      const uint32_t ui_scope = frame_timer ? frame_timer.begin(cmd, "imgui") : 0;
      VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
      rp.renderPass = ui_pass->handle();
      rp.framebuffer = ui_fbs[index].handle();
      rp.renderArea = {{0, 0}, swapchain.extent};
      vkCmdBeginRenderPass(cmd, &rp, VK_SUBPASS_CONTENTS_INLINE);
      ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
      vkCmdEndRenderPass(cmd);
      if (frame_timer) frame_timer.end(cmd, ui_scope);
      const bool shoot = !shots.empty() && swapchain.transfer_src;
      gpu::Image shot_image;
      if (shoot) {
        const VkDeviceSize bytes = VkDeviceSize(W) * H * 4;
        if (!shot_buffer || shot_buffer.size() != bytes) {
          auto b = gpu::Buffer::create(ctx, {.size = bytes, .usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                             .memory = gpu::MemoryKind::HostVisible, .debug_name = "screenshot"});
          if (!b) return report(b.error());
          shot_buffer = std::move(*b);
        }
        shot_image = gpu::Image::wrap(w.device, swapchain.images[index], swapchain.views[index].handle(), VK_NULL_HANDLE,
                                      {.width = W, .height = H, .format = *format, .usage = 0});
        gpu::transition_image(cmd, shot_image, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
        gpu::copy_image_to_buffer(cmd, shot_image, shot_buffer.handle());
        gpu::transition_image(cmd, shot_image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR);
      }
      vkEndCommandBuffer(cmd);
      const VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
      VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
      const VkSemaphore acq = acquired->handle(), ren = rendered->handle();
      si.waitSemaphoreCount = 1;
      si.pWaitSemaphores = &acq;
      si.pWaitDstStageMask = &wait_stage;
      si.commandBufferCount = 1;
      si.pCommandBuffers = &cmd;
      si.signalSemaphoreCount = 1;
      si.pSignalSemaphores = &ren;
      if (VkResult r = gpu::queue_submit(w.queue, 1, &si, fence->handle()); r != VK_SUCCESS) {
        if (r == VK_ERROR_DEVICE_LOST)
          return report(fail(ErrorCode::DeviceLost, "the Vulkan device was lost (VK_ERROR_DEVICE_LOST) submitting frame ",
                             frame));
        return report(fail(ErrorCode::Internal, "vkQueueSubmit of frame ", frame, " failed (VkResult ", int(r), ")"));
      }
      const auto t_submitted = std::chrono::steady_clock::now();
      VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
      pi.waitSemaphoreCount = 1;
      pi.pWaitSemaphores = &ren;
      pi.swapchainCount = 1;
      pi.pSwapchains = &swapchain.handle;
      pi.pImageIndices = &index;
      vkQueuePresentKHR(w.queue, &pi);
      const auto t_presented = std::chrono::steady_clock::now();
      if (!shots.empty()) {
        if (!shoot) return report(fail(ErrorCode::Unsupported, "sim: the swapchain cannot be read (no TRANSFER_SRC)"));
        (void)fence->wait();
        render::RgbImage img{W, H, std::vector<uint8_t>(size_t(W) * H * 3)};
        const uint8_t* src = static_cast<const uint8_t*>(shot_buffer.mapped());
        const bool bgra = *format == VK_FORMAT_B8G8R8A8_UNORM || *format == VK_FORMAT_B8G8R8A8_SRGB;
        for (size_t i = 0; i < size_t(W) * H; ++i) {
          img.rgb[3 * i] = src[4 * i + (bgra ? 2 : 0)];
          img.rgb[3 * i + 1] = src[4 * i + 1];
          img.rgb[3 * i + 2] = src[4 * i + (bgra ? 0 : 2)];
        }
        for (const std::string& path : shots) {
          if (Status s = render::write_png(path, img); !s) return report(s.error());
          std::cerr << "sonovox sim: screenshot " << path << " (frame " << frame << ")\n";
        }
      }
      (void)fence->wait();
      const auto t3 = std::chrono::steady_clock::now();
      last_rig_ms = std::chrono::duration<double, std::milli>(t1 - t_rig).count();
      last_scan_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
      last_place_ms = std::chrono::duration<double, std::milli>(t_placed - t1).count();
      last_render_ms = std::chrono::duration<double, std::milli>(t3 - t2).count();
      last_frame_ms = std::chrono::duration<double, std::milli>(t3 - t0).count();
      if (frame >= 3) {
        frame_ms.push_back(last_frame_ms);
        scan_ms.push_back(last_scan_ms);
        render_ms.push_back(last_render_ms);
        rig_ms.push_back(last_rig_ms);
        place_ms.push_back(last_place_ms);
        for (const StageTime& st : last_stages) stage_ms[st.stage].push_back(st.gpu_ms);
        auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
        part_ms["ui"].push_back(ms(t2, t_ui));
        part_ms["acquire"].push_back(ms(t_ui, t_acquired));
        part_ms["record_submit"].push_back(ms(t_acquired, t_submitted));
        part_ms["present"].push_back(ms(t_submitted, t_presented));
        part_ms["wait"].push_back(ms(t_presented, t3));
        if (frame_timer) {
          if (auto gt = frame_timer.read()) {
            for (const gpu::StageTiming& g : *gt) part_ms["gpu_" + g.label].push_back(g.ms);
          }
        }
      }
    }
    vkDeviceWaitIdle(w.device);
    if (o.bench) {
      nlohmann::json j;
      j["body"] = o.body;
      j["device"] = ctx.info().name;
      j["size"] = {swapchain.extent.width, swapchain.extent.height};
      j["msaa"] = int(renderer->samples());
      j["skin_triangles"] = meshes->skin().triangle_count();
      j["lines"] = probe.lines;
      j["scan_image"] = {probe.image_width, probe.image_height};
      j["frames_measured"] = frame_ms.size();
      j["median_frame_ms"] = median(frame_ms);
      j["fps"] = 1000.0 / std::max(median(frame_ms), 1e-9);
      j["median_scan_ms"] = median(scan_ms);
      j["median_render_present_ms"] = median(render_ms);
      j["median_pose_map_ms"] = median(rig_ms);
      j["median_probe_place_ms"] = median(place_ms);  // part of median_scan_ms
      for (const auto& [stage, v] : stage_ms) j["median_gpu_ms"][stage] = median(v);
      // Parts of median_render_present_ms: ImGui frame, swapchain acquire, record + submit, present call,
      // the wait for the frame's fence (the device drawing it; screenshots too).
      for (const auto& [part, v] : part_ms) j["median_render_parts_ms"][part] = median(v);
      if (rig) {
        j["rig"] = rig->posed().rig().name;
        j["pose"] = rig->pose().name;
        j["breathing"] = rig->breathing();
        j["mapping"] = std::string(mapping_mode_name(rig->mapping_mode()));
      }
      std::cout << j.dump(2) << "\n";
    }
    if (validation && ctx.validation_message_count() > 0) {
      std::cerr << "sonovox sim: " << ctx.validation_message_count() << " validation messages:\n"
                << ctx.validation_report() << "\n";
      rc = 8;
    }
  }  // teardown: wait for the device, ImGui's objects, then every GPU object of the block
  return rc;
}

}  // namespace sonovox::sim
