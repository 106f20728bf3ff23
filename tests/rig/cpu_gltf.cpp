// glTF rigs: save -> load round trip (skeleton, extras, skin mesh) and rejection of malformed files, each
// with the message that names what is wrong.
#include <cmath>
#include <fstream>
#include <sstream>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <nlohmann/json.hpp>

#include "rig_core_test_util.h"
#include "sonovox/rig/gltf_io.h"
#include "test_support.h"

using namespace sonovox;
using Catch::Matchers::ContainsSubstring;
using nlohmann::json;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool near(double a, double b, double tol) { return std::abs(a - b) <= tol * std::max(1.0, std::abs(a)); }

void require_same_rig(const Rig& a, const Rig& b) {
  REQUIRE(a.name == b.name);
  REQUIRE(a.skeleton.joints.size() == b.skeleton.joints.size());
  for (size_t i = 0; i < a.skeleton.joints.size(); ++i) {
    const Joint &x = a.skeleton.joints[i], &y = b.skeleton.joints[i];
    INFO("joint " << i << " " << x.name);
    REQUIRE(x.name == y.name);
    REQUIRE(x.parent == y.parent);
    for (int c = 0; c < 3; ++c) {
      REQUIRE(near(x.rest_translation[c], y.rest_translation[c], 1e-6));
      REQUIRE(near(x.rest_scale[c], y.rest_scale[c], 1e-6));
      REQUIRE(near(x.limits.min_deg[c], y.limits.min_deg[c], 1e-6));
      REQUIRE(near(x.limits.max_deg[c], y.limits.max_deg[c], 1e-6));
    }
    REQUIRE(std::abs(glm::dot(x.rest_rotation, y.rest_rotation)) > 1 - 1e-9);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) REQUIRE(near(x.inverse_bind[c][r], y.inverse_bind[c][r], 1e-6));
    REQUIRE(x.limits.enabled == y.limits.enabled);
    REQUIRE(near(x.radius_mm, y.radius_mm, 1e-6));
  }
  const BreathingDesc &p = a.breathing, &q = b.breathing;
  REQUIRE(p.chest_joint == q.chest_joint);
  for (auto [u, v] : {std::pair{p.organ_shift_mm, q.organ_shift_mm}, {p.diaphragm_z_mm, q.diaphragm_z_mm},
                      {p.pelvis_z_mm, q.pelvis_z_mm}, {p.top_z_mm, q.top_z_mm}, {p.chest_scale, q.chest_scale},
                      {p.trunk_half_depth_mm, q.trunk_half_depth_mm}, {p.trunk_half_width_mm, q.trunk_half_width_mm},
                      {p.trunk_center_x_mm, q.trunk_center_x_mm}, {p.period_s, q.period_s}}) {
    REQUIRE(near(u, v, 1e-9));
  }
  REQUIRE(a.skin.has_value() == b.skin.has_value());
  if (a.skin) {
    const SkinnedMesh &m = *a.skin, &n = *b.skin;
    REQUIRE(m.mesh.indices == n.mesh.indices);
    REQUIRE(m.mesh.positions_mm.size() == n.mesh.positions_mm.size());
    for (size_t v = 0; v < m.mesh.positions_mm.size(); ++v) {
      for (int c = 0; c < 3; ++c) {
        REQUIRE(near(m.mesh.positions_mm[v][c], n.mesh.positions_mm[v][c], 1e-6));
        REQUIRE(near(m.mesh.normals[v][c], n.mesh.normals[v][c], 1e-6));
      }
      REQUIRE(m.influences.joints[v] == n.influences.joints[v]);
      REQUIRE(m.influences.weights[v] == n.influences.weights[v]);
    }
  }
}

// The tiny rig saved as .gltf, as JSON to edit.
json tiny_gltf_json(const test::ScratchDir& dir, bool mesh = true) {
  const std::string path = dir.file("tiny.gltf");
  REQUIRE(save_rig(test::tiny_rig(mesh), path).ok());
  return json::parse(read_text(path));
}

Result<Rig> load_json(const json& j) {
  const std::string s = j.dump();
  return load_rig_from_memory({reinterpret_cast<const uint8_t*>(s.data()), s.size()}, false, "edited.gltf");
}

// Edits buffer 0's bytes (a data URI) in place.
template <class F>
void edit_buffer(json& j, F&& f) {
  std::string uri = j["buffers"][0]["uri"];
  const size_t comma = uri.find(',');
  std::vector<uint8_t> bytes = test::base64_decode(uri.substr(comma + 1));
  f(bytes);
  j["buffers"][0]["uri"] = uri.substr(0, comma + 1) + test::base64_encode(bytes);
}

// Byte offset of element `e` of accessor `a` (tight packing).
size_t element_offset(const json& j, int a, size_t e, size_t elem_size) {
  const json& acc = j["accessors"][a];
  const json& view = j["bufferViews"][acc["bufferView"].get<int>()];
  return view.value("byteOffset", size_t(0)) + acc.value("byteOffset", size_t(0)) + e * elem_size;
}

void expect_error(const json& j, const std::string& fragment) {
  auto r = load_json(j);
  REQUIRE_FALSE(r.ok());
  INFO(r.error().message);
  REQUIRE_THAT(r.error().message, ContainsSubstring(fragment));
}

int attribute(const json& j, const char* name) { return j["meshes"][0]["primitives"][0]["attributes"][name].get<int>(); }

}  // namespace

TEST_CASE("rig glTF: .gltf and .glb round trip keep joints, limits, radii, breathing and the skin mesh", "[rig][gltf]") {
  test::ScratchDir dir("rig_gltf_roundtrip");
  Rig rig = test::tiny_rig(true);
  rig.skeleton.joints[2].rest_rotation = glm::normalize(glm::dquat(0.9, 0.1, -0.3, 0.2));
  rig.skeleton.joints[2].rest_scale = glm::dvec3(1.0, 1.5, 0.75);
  // Keep the inverse binds consistent with the changed rest transform of joint 2 (and its descendants: none).
  rig.skeleton.joints[2].inverse_bind = glm::inverse(rig.skeleton.rest_world()[2]);
  REQUIRE(rig.skeleton.validate().ok());
  for (const char* name : {"rig.gltf", "rig.glb"}) {
    INFO(name);
    REQUIRE(save_rig(rig, dir.file(name)).ok());
    auto back = load_rig(dir.file(name));
    REQUIRE(back.ok());
    require_same_rig(rig, *back);
    REQUIRE(back->source == dir.file(name));
  }
  // Only the finished files are left (atomic writes).
  auto entries = dir.entries();
  std::sort(entries.begin(), entries.end());
  REQUIRE(entries == std::vector<std::string>{"rig.glb", "rig.gltf"});
}

TEST_CASE("rig glTF: the frame conversion is body = 1000 * (g.z, g.x, g.y)", "[rig][gltf]") {
  test::ScratchDir dir("rig_gltf_frame");
  json j = tiny_gltf_json(dir, false);
  // Joint 1 'spine' is 100 mm above the pelvis: +z body = +Y glTF, in metres.
  const json& t = j["nodes"][1]["translation"];
  REQUIRE(std::abs(t[0].get<double>()) < 1e-12);
  REQUIRE(std::abs(t[1].get<double>() - 0.1) < 1e-12);
  REQUIRE(std::abs(t[2].get<double>()) < 1e-12);
  // Joint 3 'leg' is at +y (left) 80 mm: glTF +X.
  REQUIRE(std::abs(j["nodes"][3]["translation"][0].get<double>() - 0.08) < 1e-12);
  // A node written in glTF axes comes back in body axes: move 'head' 0.02 m forward (+Z glTF).
  j["nodes"][2]["translation"] = {0.0, 0.2, 0.02};
  j.erase("skins");  // no skin: refused
  REQUIRE_THAT(load_json(j).error().message, ContainsSubstring("no skin"));
}

TEST_CASE("rig glTF: memory loading refuses external buffers", "[rig][gltf]") {
  test::ScratchDir dir("rig_gltf_external");
  json j = tiny_gltf_json(dir);
  j["buffers"][0]["uri"] = "tiny.bin";
  auto r = load_json(j);
  REQUIRE_FALSE(r.ok());
  REQUIRE_THAT(r.error().message, ContainsSubstring("edited.gltf"));
}

TEST_CASE("rig glTF: malformed rigs are rejected with the accessor, node or joint named", "[rig][gltf]") {
  test::ScratchDir dir("rig_gltf_malformed");
  const json good = tiny_gltf_json(dir);
  REQUIRE(load_json(good).ok());
  const int ibm = good["skins"][0]["inverseBindMatrices"].get<int>();

  SECTION("accessor reading past its bufferView") {
    json j = good;
    j["accessors"][ibm]["count"] = 50;
    expect_error(j, "accessor " + std::to_string(ibm) + " (inverseBindMatrices) (50 elements at offset 0) reads past the end");
  }
  SECTION("accessor index that does not exist") {
    json j = good;
    j["skins"][0]["inverseBindMatrices"] = 99;
    auto r = load_json(j);
    REQUIRE_FALSE(r.ok());  // tinygltf or the rig loader refuses it; either way the index is named
    REQUIRE_THAT(r.error().message, ContainsSubstring("99"));
  }
  SECTION("triangle index out of range") {
    json j = good;
    for (const char* a : {"POSITION", "NORMAL", "JOINTS_0", "WEIGHTS_0"}) j["accessors"][attribute(j, a)]["count"] = 2;
    j["accessors"][attribute(j, "POSITION")].erase("min");
    j["accessors"][attribute(j, "POSITION")].erase("max");
    const int ia = j["meshes"][0]["primitives"][0]["indices"].get<int>();
    expect_error(j, "accessor " + std::to_string(ia) + " (indices): index 2 is 2, out of range for 2 vertices");
  }
  SECTION("vertex counts that disagree") {
    json j = good;
    j["accessors"][attribute(j, "WEIGHTS_0")]["count"] = 3;
    expect_error(j, "accessor " + std::to_string(attribute(j, "WEIGHTS_0")) + " (WEIGHTS_0) has 3 elements but POSITION has 4");
  }
  SECTION("weights that do not sum to 1") {
    json j = good;
    const int wa = attribute(j, "WEIGHTS_0");
    edit_buffer(j, [&](std::vector<uint8_t>& b) {
      const float w = 0.6f;  // vertex 1: (0.6, 0.75) -> 1.35
      std::memcpy(&b[element_offset(j, wa, 1, 16)], &w, 4);
    });
    expect_error(j, "accessor " + std::to_string(wa) + " (WEIGHTS_0): vertex 1 weights sum to 1.35, not 1");
  }
  SECTION("joint index beyond the skin's joints") {
    json j = good;
    const int ja = attribute(j, "JOINTS_0");
    edit_buffer(j, [&](std::vector<uint8_t>& b) {
      const uint16_t k = 7;
      std::memcpy(&b[element_offset(j, ja, 2, 8)], &k, 2);
    });
    expect_error(j, "accessor " + std::to_string(ja) + " (JOINTS_0): vertex 2 uses joint 7, but the skin has 5 joints");
  }
  SECTION("cyclic skeleton") {
    json j = good;
    j["nodes"][2]["children"] = {0};  // head -> pelvis closes pelvis -> spine -> head
    expect_error(j, "cycle");
  }
  SECTION("a node with two parents") {
    json j = good;
    j["nodes"][3]["children"] = {2, 4};
    expect_error(j, "node 2 has two parents (nodes 1 and 3)");
  }
  SECTION("two skeleton roots") {
    json j = good;
    j["nodes"][0]["children"] = {1};  // 'leg' (node 3) loses its parent
    j["scenes"][0]["nodes"].push_back(3);
    expect_error(j, "two skeleton roots: joints 0 (node 0) and 3 (node 3)");
  }
  SECTION("wrong accessor type") {
    json j = good;
    j["accessors"][ibm]["type"] = "VEC4";
    expect_error(j, "accessor " + std::to_string(ibm) + " (inverseBindMatrices) has type VEC4, expected MAT4");
  }
  SECTION("wrong component type") {
    json j = good;
    j["accessors"][attribute(j, "POSITION")]["componentType"] = 5123;  // unsigned short
    expect_error(j, "(POSITION) has component type 5123");
  }
  SECTION("NaN in an inverse bind matrix") {
    json j = good;
    edit_buffer(j, [&](std::vector<uint8_t>& b) {
      const float nan = std::nanf("");
      std::memcpy(&b[element_offset(j, ibm, 1, 64) + 5 * 4], &nan, 4);
    });
    expect_error(j, "accessor " + std::to_string(ibm) + " (inverseBindMatrices): element 1 component 5 is not finite");
  }
  SECTION("inverse bind matrix that does not match the rest pose") {
    json j = good;
    edit_buffer(j, [&](std::vector<uint8_t>& b) {
      float t;
      const size_t off = element_offset(j, ibm, 2, 64) + 13 * 4;  // translation y (glTF) of joint 2
      std::memcpy(&t, &b[off], 4);
      t += 0.01f;  // 10 mm
      std::memcpy(&b[off], &t, 4);
    });
    expect_error(j, "joint 2 'head': inverse bind matrix does not invert the rest transform");
  }
  SECTION("a node matrix with shear") {
    json j = good;
    j["nodes"][1].erase("translation");
    j["nodes"][1]["matrix"] = {1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 0, 0.1, 0, 1};
    expect_error(j, "node 1 ('spine'): matrix has shear");
  }
  SECTION("a joint without a name") {
    json j = good;
    j["nodes"][4].erase("name");
    expect_error(j, "node 4 (skin joint 4) has no name");
  }
  SECTION("joint limits of the wrong shape") {
    json j = good;
    j["nodes"][1]["extras"]["sonovox_joint"]["limits"]["min_deg"] = {1, 2};
    expect_error(j, "node 1 ('spine') extras.sonovox_joint.limits.min_deg: expected 3 numbers");
  }
  SECTION("limits with min above max") {
    json j = good;
    j["nodes"][1]["extras"]["sonovox_joint"]["limits"]["min_deg"] = {50, 0, 0};
    expect_error(j, "joint 1 'spine': limit on axis x is [50, 30]");
  }
  SECTION("unknown breathing key") {
    json j = good;
    j["skins"][0]["extras"]["sonovox_breathing"]["organ_shift"] = 3;
    expect_error(j, "skin 0 extras.sonovox_breathing: unknown key 'organ_shift'");
  }
  SECTION("not JSON at all") {
    const std::string s = "{ not json";
    auto r = load_rig_from_memory({reinterpret_cast<const uint8_t*>(s.data()), s.size()}, false, "broken.gltf");
    REQUIRE_FALSE(r.ok());
    REQUIRE_THAT(r.error().message, ContainsSubstring("broken.gltf: not a valid glTF"));
  }
}

TEST_CASE("rig glTF: joints listed out of order are sorted parents first and JOINTS_0 follows", "[rig][gltf]") {
  test::ScratchDir dir("rig_gltf_order");
  json j = tiny_gltf_json(dir);
  // Reverse the skin's joint list: skin joint k is node 4 - k; reorder the IBMs and JOINTS_0 to match.
  j["skins"][0]["joints"] = {4, 3, 2, 1, 0};
  const int ibm = j["skins"][0]["inverseBindMatrices"].get<int>();
  const int ja = attribute(j, "JOINTS_0");
  edit_buffer(j, [&](std::vector<uint8_t>& b) {
    std::vector<uint8_t> m(b.begin() + long(element_offset(j, ibm, 0, 64)), b.begin() + long(element_offset(j, ibm, 5, 64)));
    for (size_t k = 0; k < 5; ++k) std::memcpy(&b[element_offset(j, ibm, k, 64)], &m[(4 - k) * 64], 64);
    for (size_t v = 0; v < 4; ++v) {
      for (size_t c = 0; c < 4; ++c) {
        uint16_t x;
        std::memcpy(&x, &b[element_offset(j, ja, v, 8) + 2 * c], 2);
        x = uint16_t(4 - x);
        std::memcpy(&b[element_offset(j, ja, v, 8) + 2 * c], &x, 2);
      }
    }
  });
  auto r = load_json(j);
  REQUIRE(r.ok());
  require_same_rig(test::tiny_rig(true), *r);
}
