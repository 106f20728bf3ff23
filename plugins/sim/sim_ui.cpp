// The simulator's ImGui panel: frame times, errors, probe settings, view options and the body's rig controls.
#include <string>

#include "imgui.h"
#include "imgui_impl_glfw.h"
#include "imgui_impl_vulkan.h"
#include "sim_app_internal.h"

namespace sonovox::sim {

// Builds this frame's ImGui draw data (recorded after the 3D view by SimApp::record).
void SimApp::draw_ui(const Layout& l) {
  ImGui_ImplVulkan_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_Once);
  ImGui::SetNextWindowSize(ImVec2(300, float(l.height) - 16), ImGuiCond_Once);
  ImGui::Begin("sonovox");
  const FrameStats& s = stats_;
  ImGui::Text("frame %.1f ms  scan %.1f ms  render %.1f ms", s.frame_ms, s.scan_ms, s.render_ms);
  ImGui::Text("pose+map %.1f ms  probe on skin %.1f ms", s.rig_ms, s.place_ms);
  if (!scan_error_.empty() || (rig_ && !rig_->error().empty())) {
    const std::string msg = scan_error_.empty() ? rig_->error() : scan_error_;
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.4f, 0.35f, 1.0f));
    ImGui::TextWrapped("%s", msg.c_str());
    ImGui::PopStyleColor();
  }
  if (ImGui::CollapsingHeader("GPU ms per stage")) {
    for (const StageTime& st : last_stages_) ImGui::Text("%-12s %6.2f", st.stage.c_str(), st.gpu_ms);
  }
  if (ImGui::CollapsingHeader("Probe", ImGuiTreeNodeFlags_DefaultOpen)) draw_probe_controls();
  if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) draw_view_controls();
  if (ImGui::CollapsingHeader("Body", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (rig_) rig_->draw_ui();
    else ImGui::TextWrapped("no rig: start with --rig RIG.gltf to pose the body and breathe (B)");
  }
  if (!status_line_.empty()) ImGui::TextWrapped("%s", status_line_.c_str());
  ImGui::End();
  ImGui::Render();
}

// Probe type (a new preset keeps the line and sample counts), depth, gain, frequency, TGC, push.
void SimApp::draw_probe_controls() {
  const char* types[] = {"convex", "linear", "phased"};
  if (ImGui::Combo("type", &probe_type_, types, 3)) {
    ProbeDesc p = probe_preset(ProbeType(probe_type_));
    p.lines = probe_.lines;
    p.samples = probe_.samples;
    probe_ = p;
  }
  float depth = float(probe_.depth_mm), gain = float(probe_.gain_db), freq = float(probe_.frequency_mhz),
        dr = float(probe_.dynamic_range_db), bw = float(probe_.bandwidth * 100.0);
  if (ImGui::SliderFloat("depth mm", &depth, 20, 250)) probe_.depth_mm = depth;
  if (ImGui::SliderFloat("gain dB", &gain, -30, 30)) probe_.gain_db = gain;
  if (ImGui::SliderFloat("frequency MHz", &freq, 1, 15)) probe_.frequency_mhz = freq;
  if (ImGui::SliderFloat("bandwidth %", &bw, 20, 120)) probe_.bandwidth = bw / 100.0;  // shorter pulse, finer speckle
  if (ImGui::SliderFloat("dyn. range dB", &dr, 20, 100)) probe_.dynamic_range_db = dr;
  for (int b = 0; b < 8; ++b) {
    float t = float(probe_.tgc_db[b]);
    const std::string label = "TGC " + std::to_string(b + 1);
    if (ImGui::SliderFloat(label.c_str(), &t, -20, 80)) probe_.tgc_db[b] = t;
  }
  float push = float(pc_.push_mm);
  if (ImGui::SliderFloat("push mm", &push, 0, 30)) pc_.push_mm = push;
  ImGui::TextWrapped("WASD/arrows slide, Q/E rotate, R/F rock, T/G fan, Z/X push, SHIFT fine");
}

// Skin opacity, what the probe plane shows in the 3D view, the tissue layers shown.
void SimApp::draw_view_controls() {
  ImGui::SliderFloat("skin opacity", &skin_opacity_, 0, 1);
  ImGui::Combo("plane", &plane_mode_, "none\0b-mode\0labels\0");
  ImGui::TextWrapped("right drag orbit, middle drag pan, wheel zoom, CTRL + left drag slides the probe");
  if (ImGui::TreeNode("tissue layers")) {
    for (auto& layer : meshes_->layers()) ImGui::Checkbox(layer.name.c_str(), &layer.visible);
    ImGui::TreePop();
  }
}

}  // namespace sonovox::sim
