// The simulator's frame: advance the rig, place the probe, scan, build the scene, record the 3D view and
// the ImGui pass, submit and present, screenshots, and the frame times --bench reports.
#include <algorithm>
#include <chrono>
#include <iostream>

#include <nlohmann/json.hpp>

#include "imgui.h"
#include "imgui_impl_vulkan.h"
#include "sim_app_internal.h"
#include "sonovox/median.h"

namespace sonovox::sim {
namespace {

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace

Status SimApp::run() {
  last_tick_ = Clock::now();
  for (int frame = 0; !quit_ && !glfwWindowShouldClose(wd_->window); ++frame) {
    FrameClock clock{.start = Clock::now()};
    const std::vector<std::string> shots = read_input(frame);
    if (Status s = resize_if_needed(); !s) return s;
    if (Status s = draw_frame(frame, shots, clock); !s) return s;
  }
  vkDeviceWaitIdle(wd_->device);
  return ok_status();
}

// Swapchain out of date / resized: rebuild.
Status SimApp::resize_if_needed() {
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(wd_->window, &fw, &fh);
  if (fw <= 0 || fh <= 0 || (uint32_t(fw) == swapchain_.extent.width && uint32_t(fh) == swapchain_.extent.height)) {
    return ok_status();
  }
  vkDeviceWaitIdle(wd_->device);
  auto ns = create_swapchain(*wd_, format_, swapchain_.handle);
  if (!ns) return ns.error();
  swapchain_ = std::move(*ns);
  return build_targets();
}

Status SimApp::draw_frame(int frame, const std::vector<std::string>& shots, FrameClock& clock) {
  // The posed, breathing body: breathing advances with time (1/30 s per frame under a replay, so a
  // replay gives the same frames at any speed); a change re-poses and rebuilds the mapping.
  (void)fence_.wait();
  const auto now = Clock::now();
  const double dt = replay_.empty() ? std::chrono::duration<double>(now - last_tick_).count() : 1.0 / 30.0;
  last_tick_ = now;
  clock.rig = Clock::now();
  if (rig_) rig_->advance(dt);
  // Ultrasound frame of this placement.
  clock.scan = Clock::now();
  const ProbePlacement at = pc_.placement(body_, rig_.get());
  clock.placed = Clock::now();
  const Layout l = layout();
  scan(frame, at, l);
  clock.scanned = Clock::now();
  const render::Scene scene = build_scene(l);
  draw_ui(l);
  clock.ui = Clock::now();

  uint32_t index = 0;
  VkResult ar = vkAcquireNextImageKHR(wd_->device, swapchain_.handle, UINT64_MAX, acquired_.handle(), VK_NULL_HANDLE,
                                      &index);
  if (ar == VK_ERROR_OUT_OF_DATE_KHR) return ok_status();  // this frame is skipped
  clock.acquired = Clock::now();
  const bool shoot = !shots.empty() && swapchain_.transfer_src;
  if (Status s = record(index, scene, shoot); !s) return s;
  if (Status s = submit_and_present(index, frame, clock); !s) return s;
  if (!shots.empty()) {
    if (!shoot) return fail(ErrorCode::Unsupported, "sim: the swapchain cannot be read (no TRANSFER_SRC)");
    if (Status s = save_screenshots(shots, frame); !s) return s;
  }
  (void)fence_.wait();
  clock.end = Clock::now();
  record_times(frame, clock);
  return ok_status();
}

// The scan is converted at the B-mode panel's size, so it is shown pixel for pixel (not resampled). A
// failed scan keeps showing the last good frame; the window shows the error, the log gets each new one once.
void SimApp::scan(int frame, const ProbePlacement& at, const Layout& l) {
  probe_.image_width = o_.scan_width > 0 ? uint32_t(o_.scan_width) : std::clamp(l.panel_w, 16u, kMaxImageSide);
  probe_.image_height = o_.scan_height > 0 ? uint32_t(o_.scan_height) : std::clamp(l.height / 2, 16u, kMaxImageSide);
  auto us = session_->scan(probe_, at, {.read_envelope = false});
  if (us) {
    scan_error_.clear();
    last_stages_ = us->stages;
    last_frame_ = std::move(*us);
    Status st = renderer_->set_probe_shape(probe_);
    if (st) st = renderer_->set_image(render::ImageSlot::BMode, render::bmode_rgba(*last_frame_));
    if (st) st = renderer_->set_image(render::ImageSlot::Labels, render::label_rgba(*last_frame_, body_.tissues()));
    if (!st) scan_error_ = "display: " + st.error().message;
  } else {
    scan_error_ = "scan: " + us.error().message;
  }
  if (scan_error_ != logged_error_) {
    if (!scan_error_.empty()) std::cerr << "sonovox sim: frame " << frame << ": " << scan_error_ << "\n";
    logged_error_ = scan_error_;
  }
}

// Layout: 3D view on the left, B-mode (top) and label slice (bottom) panels on the right.
render::Scene SimApp::build_scene(const Layout& l) const {
  const uint32_t W = l.width, H = l.height, pw = l.panel_w;
  render::Scene scene;
  if (rig_) rig_->fill(*meshes_, scene);
  else meshes_->fill(scene);
  scene.skin_opacity = skin_opacity_;
  if (last_frame_) {
    scene.probe = last_frame_->frame;
    scene.fan = last_frame_->fan;
  }
  scene.plane = plane_mode_ == 0   ? render::PlaneContent::None
                : plane_mode_ == 1 ? render::PlaneContent::BMode : render::PlaneContent::Labels;
  scene.view3d = {0, 0, W - pw, H};
  scene.panels = {{render::ImageSlot::BMode, int32_t(W - pw), 0, pw, H / 2},
                  {render::ImageSlot::Labels, int32_t(W - pw), int32_t(H / 2), pw, H - H / 2}};
  return scene;
}

// The re-skinning, the 3D view and panels, the ImGui pass and (when shooting) the image's copy to the
// readback buffer, into the frame's command buffer.
Status SimApp::record(uint32_t index, const render::Scene& scene, bool shoot) {
  (void)fence_.reset();
  vkResetCommandBuffer(cmd_, 0);
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  vkBeginCommandBuffer(cmd_, &bi);
  if (frame_timer_) frame_timer_.reset(cmd_);
  const uint32_t draw_scope = frame_timer_ ? frame_timer_.begin(cmd_, "draw") : 0;
  if (rig_) {
    if (Status s = rig_->record_skin(cmd_); !s) return s;
  }
  if (Status s = renderer_->record(cmd_, target_, index, scene, orbit_.camera()); !s) return s;
  if (frame_timer_) frame_timer_.end(cmd_, draw_scope);
  const uint32_t ui_scope = frame_timer_ ? frame_timer_.begin(cmd_, "imgui") : 0;
  VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  rp.renderPass = ui_pass_.handle();
  rp.framebuffer = ui_fbs_[index].handle();
  rp.renderArea = {{0, 0}, swapchain_.extent};
  vkCmdBeginRenderPass(cmd_, &rp, VK_SUBPASS_CONTENTS_INLINE);
  ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd_);
  vkCmdEndRenderPass(cmd_);
  if (frame_timer_) frame_timer_.end(cmd_, ui_scope);
  if (shoot) {
    const uint32_t W = swapchain_.extent.width, H = swapchain_.extent.height;
    const VkDeviceSize bytes = VkDeviceSize(W) * H * 4;
    if (!shot_buffer_ || shot_buffer_.size() != bytes) {
      auto b = gpu::Buffer::create(*ctx_, {.size = bytes, .usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                           .memory = gpu::MemoryKind::HostVisible, .debug_name = "screenshot"});
      if (!b) return b.error();
      shot_buffer_ = std::move(*b);
    }
    const gpu::Image shot_image =
        gpu::Image::wrap(wd_->device, swapchain_.images[index], swapchain_.views[index].handle(), VK_NULL_HANDLE,
                         {.width = W, .height = H, .format = format_, .usage = 0});
    gpu::transition_image(cmd_, shot_image, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    gpu::copy_image_to_buffer(cmd_, shot_image, shot_buffer_.handle());
    gpu::transition_image(cmd_, shot_image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR);
  }
  vkEndCommandBuffer(cmd_);
  return ok_status();
}

Status SimApp::submit_and_present(uint32_t index, int frame, FrameClock& clock) {
  const VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  const VkSemaphore acq = acquired_.handle(), ren = rendered_.handle();
  const VkSubmitInfo si{.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .waitSemaphoreCount = 1, .pWaitSemaphores = &acq,
                        .pWaitDstStageMask = &wait_stage, .commandBufferCount = 1, .pCommandBuffers = &cmd_,
                        .signalSemaphoreCount = 1, .pSignalSemaphores = &ren};
  if (VkResult r = gpu::queue_submit(wd_->queue, 1, &si, fence_.handle()); r != VK_SUCCESS) {
    if (r == VK_ERROR_DEVICE_LOST)
      return fail(ErrorCode::DeviceLost, "the Vulkan device was lost (VK_ERROR_DEVICE_LOST) submitting frame ", frame);
    return fail(ErrorCode::Internal, "vkQueueSubmit of frame ", frame, " failed (VkResult ", int(r), ")");
  }
  clock.submitted = Clock::now();
  const VkPresentInfoKHR pi{.sType = VK_STRUCTURE_TYPE_PRESENT_INFO_KHR, .waitSemaphoreCount = 1,
                            .pWaitSemaphores = &ren, .swapchainCount = 1, .pSwapchains = &swapchain_.handle,
                            .pImageIndices = &index};
  vkQueuePresentKHR(wd_->queue, &pi);
  clock.presented = Clock::now();
  return ok_status();
}

// The frame's readback (BGRA or RGBA) as RGB, written to every path asked for.
Status SimApp::save_screenshots(const std::vector<std::string>& shots, int frame) {
  (void)fence_.wait();
  const uint32_t W = swapchain_.extent.width, H = swapchain_.extent.height;
  render::RgbImage img{W, H, std::vector<uint8_t>(size_t(W) * H * 3)};
  const uint8_t* src = static_cast<const uint8_t*>(shot_buffer_.mapped());
  const bool bgra = format_ == VK_FORMAT_B8G8R8A8_UNORM || format_ == VK_FORMAT_B8G8R8A8_SRGB;
  for (size_t i = 0; i < size_t(W) * H; ++i) {
    img.rgb[3 * i] = src[4 * i + (bgra ? 2 : 0)];
    img.rgb[3 * i + 1] = src[4 * i + 1];
    img.rgb[3 * i + 2] = src[4 * i + (bgra ? 0 : 2)];
  }
  for (const std::string& path : shots) {
    if (Status s = render::write_png(path, img); !s) return s;
    std::cerr << "sonovox sim: screenshot " << path << " (frame " << frame << ")\n";
  }
  return ok_status();
}

// The panel's readouts; from frame 3 on (past the first frames' pipeline and allocation costs) the samples
// --bench takes medians of.
void SimApp::record_times(int frame, const FrameClock& c) {
  FrameStats& s = stats_;
  s.rig_ms = ms_between(c.rig, c.scan);
  s.scan_ms = ms_between(c.scan, c.scanned);
  s.place_ms = ms_between(c.scan, c.placed);
  s.render_ms = ms_between(c.scanned, c.end);
  s.frame_ms = ms_between(c.start, c.end);
  if (frame < 3) return;
  s.frames.push_back(s.frame_ms);
  s.scans.push_back(s.scan_ms);
  s.renders.push_back(s.render_ms);
  s.rigs.push_back(s.rig_ms);
  s.places.push_back(s.place_ms);
  for (const StageTime& st : last_stages_) s.stage_ms[st.stage].push_back(st.gpu_ms);
  s.part_ms["ui"].push_back(ms_between(c.scanned, c.ui));
  s.part_ms["acquire"].push_back(ms_between(c.ui, c.acquired));
  s.part_ms["record_submit"].push_back(ms_between(c.acquired, c.submitted));
  s.part_ms["present"].push_back(ms_between(c.submitted, c.presented));
  s.part_ms["wait"].push_back(ms_between(c.presented, c.end));
  if (frame_timer_) {
    if (auto gt = frame_timer_.read()) {
      for (const gpu::StageTiming& g : *gt) s.part_ms["gpu_" + g.label].push_back(g.ms);
    }
  }
}

int SimApp::finish() {
  if (o_.bench) print_bench();
  if (validation_ && ctx_->validation_message_count() > 0) {
    std::cerr << "sonovox sim: " << ctx_->validation_message_count() << " validation messages:\n"
              << ctx_->validation_report() << "\n";
    return 8;
  }
  return 0;
}

void SimApp::print_bench() const {
  const FrameStats& s = stats_;
  nlohmann::json j;
  j["body"] = o_.body;
  j["device"] = ctx_->info().name;
  j["size"] = {swapchain_.extent.width, swapchain_.extent.height};
  j["msaa"] = int(renderer_->samples());
  j["skin_triangles"] = meshes_->skin().triangle_count();
  j["lines"] = probe_.lines;
  j["scan_image"] = {probe_.image_width, probe_.image_height};
  j["frames_measured"] = s.frames.size();
  j["median_frame_ms"] = median(s.frames);
  j["fps"] = 1000.0 / std::max(median(s.frames), 1e-9);
  j["median_scan_ms"] = median(s.scans);
  j["median_render_present_ms"] = median(s.renders);
  j["median_pose_map_ms"] = median(s.rigs);
  j["median_probe_place_ms"] = median(s.places);  // part of median_scan_ms
  for (const auto& [stage, v] : s.stage_ms) j["median_gpu_ms"][stage] = median(v);
  // Parts of median_render_present_ms: ImGui frame, swapchain acquire, record + submit, present call,
  // the wait for the frame's fence (the device drawing it; screenshots too).
  for (const auto& [part, v] : s.part_ms) j["median_render_parts_ms"][part] = median(v);
  if (rig_) {
    j["rig"] = rig_->posed().rig().name;
    j["pose"] = rig_->pose().name;
    j["breathing"] = rig_->breathing();
    j["mapping"] = std::string(mapping_mode_name(rig_->mapping_mode()));
  }
  std::cout << j.dump(2) << "\n";
}

}  // namespace sonovox::sim
