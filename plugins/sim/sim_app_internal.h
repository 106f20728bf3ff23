#pragma once
// The simulator application inside sonovox-sim (private): one SimApp holds the window, the GPU objects and
// the scene state; its parts live in set-up (sim_app.cpp), input (sim_input.cpp), frame (sim_frame.cpp)
// and the ImGui panels (sim_ui.cpp).
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "sim_app.h"
#include "sim_replay.h"
#include "sim_rig.h"
#include "sim_window.h"
#include "sonovox/render/body_scene.h"
#include "sonovox/render/renderer.h"
#include "sonovox/session/scan_session.h"
#include "sonovox/volume/body.h"

namespace sonovox::sim {

using Clock = std::chrono::steady_clock;

// The probe as a sonographer moves it: a contact point on the skin, beam and lateral axes, push depth.
struct ProbeControl {
  glm::dvec3 surface_mm{0.0};
  glm::dvec3 beam{-1, 0, 0};
  glm::dvec3 lateral{0, 0, 1};
  double push_mm = 0.0;
  // On the skin: the rest skin, or the posed skin through the rig's mapper.
  ProbePlacement placement(const LabelVolume& body, const SimRig* rig);
  glm::dvec3 elevation() const { return glm::normalize(glm::cross(lateral, beam)); }
};

// Replayed input as it stands, and the cursor of the last frame (for drag deltas).
struct Input {
  std::set<std::string> held;  // replay + keyboard
  double mx = 0, my = 0, last_mx = 0, last_my = 0, scroll = 0;
  bool buttons[3] = {false, false, false};
};

// The cursor and mouse buttons of this frame (window pixels), from the replay or the live window.
struct Pointer {
  double x = 0, y = 0;
  bool left = false, right = false, middle = false;
};

// Window pixels of the layout: 3D view on the left, B-mode (top) and label slice (bottom) panels of
// `panel_w` on the right.
struct Layout {
  uint32_t width = 0, height = 0, panel_w = 0;
  uint32_t view_w() const { return width - panel_w; }
};

// Host clock stamps of one frame; --bench splits render + present into the parts between them.
struct FrameClock {
  Clock::time_point start, rig, scan, placed, scanned, ui, acquired, submitted, presented, end;
};

// The last frame's milliseconds (the panel shows them) and, from frame 3 on, every frame's (--bench).
struct FrameStats {
  double frame_ms = 0, scan_ms = 0, render_ms = 0, rig_ms = 0, place_ms = 0;
  std::vector<double> frames, scans, renders, rigs, places;
  std::map<std::string, std::vector<double>> stage_ms;
  std::map<std::string, std::vector<double>> part_ms;  // the render + present time, by part
};

class SimApp {
 public:
  explicit SimApp(const SimOptions& options) : o_(options) {}
  // Waits for the device and shuts ImGui down (once it was initialised) before any GPU object goes.
  ~SimApp();
  SimApp(const SimApp&) = delete;
  SimApp& operator=(const SimApp&) = delete;

  Status set_up();
  // The frame loop, until the window closes, --frames are done or the replay quits.
  Status run();
  // --bench JSON and the validation check after the loop: the exit code.
  int finish();

 private:
  // Set-up (sim_app.cpp).
  Status load_inputs();
  Status set_up_device();
  Status build_targets();
  Status set_up_scene();
  Status set_up_sync();
  Status set_up_imgui();
  Layout layout() const;

  // Input (sim_input.cpp).
  static void scroll_callback(GLFWwindow* window, double dx, double dy);
  static void key_callback(GLFWwindow* window, int key, int scancode, int action, int mods);
  std::vector<std::string> read_input(int frame);  // the screenshots this frame asks for
  std::set<std::string> apply_replay(int frame, std::vector<std::string>& shots);
  void apply_rig_event(const ReplayEvent& e);
  Pointer read_pointer() const;
  void drag_probe(const Pointer& p, const std::set<std::string>& keys);
  void move_camera(const Pointer& p);
  void move_probe(const std::set<std::string>& keys);

  // Frame (sim_frame.cpp).
  Status resize_if_needed();
  Status draw_frame(int frame, const std::vector<std::string>& shots, FrameClock& clock);
  void scan(int frame, const ProbePlacement& at, const Layout& l);
  render::Scene build_scene(const Layout& l) const;
  Status record(uint32_t index, const render::Scene& scene, bool shoot);
  Status submit_and_present(uint32_t index, int frame, FrameClock& clock);
  Status save_screenshots(const std::vector<std::string>& shots, int frame);
  void record_times(int frame, const FrameClock& clock);
  void print_bench() const;

  // UI (sim_ui.cpp).
  void draw_ui(const Layout& l);
  void draw_probe_controls();
  void draw_view_controls();

  const SimOptions o_;
  std::string rig_spec_;  // empty: no rig
  SimRigOptions rig_options_;
  bool validation_ = false;
  std::vector<ReplayEvent> replay_;
  LabelVolume body_;

  // GPU objects, declared in the order they are made: they die in reverse, before the window's device.
  std::unique_ptr<WindowDevice> wd_;
  std::optional<gpu::Context> ctx_;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  Swapchain swapchain_;
  std::optional<render::Renderer> renderer_;
  gpu::RenderPass ui_pass_;
  render::RenderTarget target_;
  std::vector<gpu::Framebuffer> ui_fbs_;
  std::optional<ScanSession> session_;  // the rig, when there is one, is attached to it
  std::unique_ptr<SimRig> rig_;
  std::optional<render::BodyScene> meshes_;
  gpu::CommandPool pool_;
  gpu::Fence fence_;
  gpu::TimestampPool frame_timer_;  // --bench: GPU timestamps of the frame's draw and its ImGui pass
  gpu::Semaphore acquired_, rendered_;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  gpu::GraphicsDescriptorPool ui_pool_;
  bool imgui_ready_ = false;  // ImGui's Vulkan objects exist: the destructor shuts them down
  gpu::Buffer shot_buffer_;   // screenshots' readback

  // Scene state.
  ProbeDesc probe_;
  ProbeControl pc_;
  render::OrbitCamera orbit_;
  float skin_opacity_ = 0.35f;
  int plane_mode_ = 1;  // 0 none, 1 b-mode, 2 labels
  int probe_type_ = 0;
  std::string status_line_, scan_error_, logged_error_;
  std::vector<StageTime> last_stages_;
  std::optional<UltrasoundFrame> last_frame_;

  // Input state: the replay's, and what the GLFW callbacks leave for the next frame.
  Input in_;
  size_t next_event_ = 0;
  bool quit_ = false;
  double scroll_ = 0.0;
  bool breath_toggle_ = false;
  Clock::time_point last_tick_;
  FrameStats stats_;
};

}  // namespace sonovox::sim
