#pragma once
// Small rigs and glTF edits for the rig-core tests (skeleton, glTF, pose, breathing).
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "sonovox/rig/skeleton.h"

namespace sonovox::test {

// pelvis (root, at z = 1000) -> spine (z = 1100) -> head (z = 1300), and pelvis -> leg (z = 900) -> foot
// (z = 500): a chain to pose. With `mesh`, a tetrahedron skinned to the joints with mixed weights.
inline Rig tiny_rig(bool mesh) {
  Rig rig;
  rig.name = "tiny";
  rig.source = "test";
  auto add = [&](const char* name, int parent, glm::dvec3 world) {
    Joint j;
    j.name = name;
    j.parent = parent;
    const glm::dvec3 pw = parent < 0 ? glm::dvec3(0) : glm::dvec3(rig.skeleton.rest_world()[size_t(parent)][3]);
    j.rest_translation = world - pw;
    j.inverse_bind = glm::translate(glm::dmat4(1.0), -world);
    j.radius_mm = 20 + parent;
    rig.skeleton.joints.push_back(j);
  };
  add("pelvis", -1, {0, 0, 1000});
  add("spine", 0, {0, 0, 1100});
  add("head", 1, {5, 0, 1300});
  add("leg", 0, {0, 80, 900});
  add("foot", 3, {0, 80, 500});
  rig.skeleton.joints[1].limits = {true, {-30, -30, -40}, {30, 60, 40}};
  rig.skeleton.joints[3].limits = {true, {-30, -120, -45}, {60, 30, 45}};
  rig.breathing.chest_joint = "spine";
  rig.breathing.organ_shift_mm = 12.5;
  rig.breathing.diaphragm_z_mm = 1150;
  rig.breathing.pelvis_z_mm = 1010;
  rig.breathing.top_z_mm = 1290;
  rig.breathing.trunk_half_depth_mm = 100;
  rig.breathing.trunk_half_width_mm = 140;
  rig.breathing.trunk_center_x_mm = 3;
  if (mesh) {
    SkinnedMesh sm;
    sm.mesh.name = "skin";
    sm.mesh.positions_mm = {{0, 0, 1000}, {50, 0, 1100}, {0, 60, 900}, {0, -40, 1200}};
    sm.mesh.normals = {{0, 0, -1}, {1, 0, 0}, {0, 1, 0}, {0, -0.6f, 0.8f}};
    sm.mesh.indices = {0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2};
    sm.influences.joints = {{0, 0, 0, 0}, {0, 1, 0, 0}, {3, 4, 0, 0}, {1, 2, 0, 0}};
    sm.influences.weights = {{1, 0, 0, 0}, {0.25f, 0.75f, 0, 0}, {0.5f, 0.5f, 0, 0}, {0.125f, 0.875f, 0, 0}};
    rig.skin = sm;
  }
  return rig;
}

// Minimal base64 for editing the embedded buffer of a .gltf in tests.
inline std::vector<uint8_t> base64_decode(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<uint8_t> out;
  int bits = 0, acc = 0;
  for (char c : s) {
    const int v = val(c);
    if (v < 0) continue;
    acc = (acc << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(uint8_t((acc >> bits) & 0xFF));
    }
  }
  return out;
}

inline std::string base64_encode(const std::vector<uint8_t>& d) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < d.size(); i += 3) {
    const uint32_t v = (uint32_t(d[i]) << 16) | (uint32_t(d[i + 1]) << 8) | d[i + 2];
    for (int k = 3; k >= 0; --k) out.push_back(t[(v >> (6 * k)) & 63]);
  }
  if (i < d.size()) {
    uint32_t v = uint32_t(d[i]) << 16;
    if (i + 1 < d.size()) v |= uint32_t(d[i + 1]) << 8;
    out.push_back(t[(v >> 18) & 63]);
    out.push_back(t[(v >> 12) & 63]);
    out.push_back(i + 1 < d.size() ? t[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

}  // namespace sonovox::test
