// The simulator's input: replayed events, the live keyboard and mouse (when ImGui does not want them),
// the orbit camera and the probe controls.
#include <cmath>
#include <map>

#include <glm/gtc/matrix_transform.hpp>

#include "imgui.h"
#include "imgui_impl_glfw.h"
#include "sim_app_internal.h"

namespace sonovox::sim {
namespace {

glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& axis, double deg) {
  return glm::dvec3(glm::rotate(glm::dmat4(1.0), glm::radians(deg), axis) * glm::dvec4(v, 0.0));
}

const std::map<std::string, int> kGlfwKeys = {
    {"W", GLFW_KEY_W}, {"A", GLFW_KEY_A}, {"S", GLFW_KEY_S}, {"D", GLFW_KEY_D}, {"Q", GLFW_KEY_Q},
    {"E", GLFW_KEY_E}, {"R", GLFW_KEY_R}, {"F", GLFW_KEY_F}, {"T", GLFW_KEY_T}, {"G", GLFW_KEY_G},
    {"Z", GLFW_KEY_Z}, {"X", GLFW_KEY_X}, {"LEFT", GLFW_KEY_LEFT}, {"RIGHT", GLFW_KEY_RIGHT},
    {"UP", GLFW_KEY_UP}, {"DOWN", GLFW_KEY_DOWN}, {"SHIFT", GLFW_KEY_LEFT_SHIFT}, {"CTRL", GLFW_KEY_LEFT_CONTROL}};

SimApp* app_of(GLFWwindow* window) { return static_cast<SimApp*>(glfwGetWindowUserPointer(window)); }

}  // namespace

ProbePlacement ProbeControl::placement(const LabelVolume& body, const SimRig* rig) {
  lateral = glm::normalize(lateral - beam * glm::dot(lateral, beam));
  ProbePlacement from{.position_mm = surface_mm - beam * 80.0, .beam = beam, .lateral = lateral};
  auto s = rig ? rig->snap(from, 400.0) : snap_to_skin(body, from, 400.0);
  if (s) surface_mm = s->position_mm;  // stays on the skin
  return {.position_mm = surface_mm + beam * push_mm, .beam = beam, .lateral = lateral};
}

// The wheel and B reach the app between frames (glfwPollEvents); ImGui sees them first.
void SimApp::scroll_callback(GLFWwindow* window, double dx, double dy) {
  ImGui_ImplGlfw_ScrollCallback(window, dx, dy);
  if (SimApp* app = app_of(window); app && !ImGui::GetIO().WantCaptureMouse) app->scroll_ += dy;
}

void SimApp::key_callback(GLFWwindow* window, int key, int scancode, int action, int mods) {
  ImGui_ImplGlfw_KeyCallback(window, key, scancode, action, mods);
  SimApp* app = app_of(window);
  if (app && key == GLFW_KEY_B && action == GLFW_PRESS && !ImGui::GetIO().WantCaptureKeyboard) {
    app->breath_toggle_ = true;
  }
}

std::vector<std::string> SimApp::read_input(int frame) {
  glfwPollEvents();
  std::vector<std::string> shots;
  const std::set<std::string> pressed_once = apply_replay(frame, shots);
  if (o_.frames > 0 && frame == o_.frames - 1) {
    if (!o_.screenshot.empty()) shots.push_back(o_.screenshot);
    quit_ = true;
  }
  // Live input (when ImGui does not want it).
  std::set<std::string> keys = in_.held;
  keys.insert(pressed_once.begin(), pressed_once.end());
  if (!ImGui::GetIO().WantCaptureKeyboard) {
    for (const auto& [name, k] : kGlfwKeys) {
      if (glfwGetKey(wd_->window, k) == GLFW_PRESS) keys.insert(name);
    }
  }
  if (breath_toggle_ || pressed_once.count("B")) {
    breath_toggle_ = false;
    if (rig_) rig_->toggle_breathing();
    else status_line_ = "breathing needs a rig: start with --rig RIG.gltf";
  }
  const Pointer p = read_pointer();
  drag_probe(p, keys);
  move_camera(p);
  move_probe(keys);
  return shots;
}

// The replay's events up to this frame: held keys and the cursor change in `in_`; the keys pressed once
// this frame are returned, screenshots asked for are added to `shots`.
std::set<std::string> SimApp::apply_replay(int frame, std::vector<std::string>& shots) {
  std::set<std::string> pressed_once;
  while (next_event_ < replay_.size() && replay_[next_event_].frame <= frame) {
    const ReplayEvent& e = replay_[next_event_++];
    if (e.type == "key_down") in_.held.insert(e.name);
    else if (e.type == "key_up") in_.held.erase(e.name);
    else if (e.type == "key") pressed_once.insert(e.name);
    else if (e.type == "mouse") { in_.mx = e.x; in_.my = e.y; }
    else if (e.type == "button") in_.buttons[e.button] = e.name == "down";
    else if (e.type == "scroll") in_.scroll += e.y;
    else if (e.type == "screenshot") shots.push_back(e.name);
    else if (e.type == "pose" || e.type == "mapping" || e.type == "breath_period") apply_rig_event(e);
    else if (e.type == "quit") quit_ = true;
  }
  return pressed_once;
}

// A replayed pose, mapping or breathing period; a failure is shown in the status line.
void SimApp::apply_rig_event(const ReplayEvent& e) {
  if (!rig_) {
    status_line_ = "replay line " + std::to_string(e.line) + ": '" + e.type + "' needs a rig";
  } else if (e.type == "pose") {
    if (Status st = rig_->select_pose(e.name); !st) status_line_ = st.error().message;
  } else if (e.type == "mapping") {
    auto m = parse_mapping_mode(e.name);
    if (m) (void)rig_->set_mapping(*m);
    else status_line_ = m.error().message;
  } else {
    rig_->set_period(e.x);
  }
}

// The replay's cursor and buttons; without a replay the window's (when ImGui does not want the mouse).
Pointer SimApp::read_pointer() const {
  Pointer p{.x = in_.mx, .y = in_.my, .left = in_.buttons[0], .right = in_.buttons[1], .middle = in_.buttons[2]};
  if (replay_.empty() && !ImGui::GetIO().WantCaptureMouse) {
    glfwGetCursorPos(wd_->window, &p.x, &p.y);
    p.left = glfwGetMouseButton(wd_->window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    p.right = glfwGetMouseButton(wd_->window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
    p.middle = glfwGetMouseButton(wd_->window, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
  }
  return p;
}

// CTRL + left drag on the 3D view: the probe slides to the skin point under the cursor (the first
// body point along the camera ray), keeping its orientation.
void SimApp::drag_probe(const Pointer& p, const std::set<std::string>& keys) {
  const Layout l = layout();
  const uint32_t view_w = l.view_w(), H = l.height;
  if (!(p.left && keys.count("CTRL") && p.x >= 0 && p.x < view_w && p.y >= 0 && p.y < H)) return;
  const glm::mat4 inv = glm::inverse(render::view_projection(orbit_.camera(), double(view_w) / double(H)));
  const float ndc_x = float(2.0 * (p.x + 0.5) / view_w - 1.0), ndc_y = float(2.0 * (p.y + 0.5) / H - 1.0);
  glm::vec4 a = inv * glm::vec4(ndc_x, ndc_y, 0.0f, 1.0f), b = inv * glm::vec4(ndc_x, ndc_y, 1.0f, 1.0f);
  const glm::dvec3 near_pt = glm::dvec3(a) / double(a.w), far_pt = glm::dvec3(b) / double(b.w);
  const glm::dvec3 dir = glm::normalize(far_pt - near_pt);
  const glm::dvec3 side = std::abs(dir.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
  const ProbePlacement ray{.position_mm = near_pt, .beam = dir, .lateral = glm::normalize(glm::cross(dir, side))};
  auto hit = rig_ ? rig_->snap(ray, 5000.0) : snap_to_skin(body_, ray, 5000.0);
  if (hit) pc_.surface_mm = hit->position_mm;
}

// Right drag orbits, middle drag pans, the wheel (replayed and live) zooms.
void SimApp::move_camera(const Pointer& p) {
  const double dx = p.x - in_.last_mx, dy = p.y - in_.last_my;
  in_.last_mx = p.x;
  in_.last_my = p.y;
  if (p.right) orbit_.orbit(-0.3 * dx, 0.3 * dy);
  if (p.middle) orbit_.pan(-orbit_.distance_mm * 0.0015 * dx, orbit_.distance_mm * 0.0015 * dy);
  const double wheel = in_.scroll + scroll_;
  in_.scroll = scroll_ = 0;
  if (wheel != 0) orbit_.zoom(std::pow(0.9, wheel));
}

// Probe motions: slide (WASD / arrows), rotate about the beam (Q/E), rock in plane (R/F),
// fan out of plane (T/G), push (Z deeper / X shallower). SHIFT: finer steps.
void SimApp::move_probe(const std::set<std::string>& keys) {
  const double step = keys.count("SHIFT") ? 0.5 : 2.0, ang = keys.count("SHIFT") ? 0.5 : 2.0;
  const glm::dvec3 elev = pc_.elevation();
  if (keys.count("A") || keys.count("LEFT")) pc_.surface_mm -= pc_.lateral * step;
  if (keys.count("D") || keys.count("RIGHT")) pc_.surface_mm += pc_.lateral * step;
  if (keys.count("W") || keys.count("UP")) pc_.surface_mm += elev * step;
  if (keys.count("S") || keys.count("DOWN")) pc_.surface_mm -= elev * step;
  if (keys.count("Q")) pc_.lateral = rotate(pc_.lateral, pc_.beam, ang);
  if (keys.count("E")) pc_.lateral = rotate(pc_.lateral, pc_.beam, -ang);
  if (keys.count("R") || keys.count("F")) {
    const double a = keys.count("R") ? ang : -ang;
    pc_.beam = rotate(pc_.beam, elev, a);
    pc_.lateral = rotate(pc_.lateral, elev, a);
  }
  if (keys.count("T") || keys.count("G")) pc_.beam = rotate(pc_.beam, pc_.lateral, keys.count("T") ? ang : -ang);
  if (keys.count("Z")) pc_.push_mm = std::min(pc_.push_mm + 0.5, 30.0);
  if (keys.count("X")) pc_.push_mm = std::max(pc_.push_mm - 0.5, 0.0);
}

}  // namespace sonovox::sim
