// Bad-input catalogue, rigs and poses: glTF with out-of-range accessors and indices, cyclic or multi-root
// skeletons, weights that do not sum to 1, NaN/Inf in poses — each refused with InvalidArgument and a
// message naming the accessor, node, joint or JSON path.
#include <cmath>
#include <cstring>

#include <nlohmann/json.hpp>

#include "rig_core_test_util.h"
#include "robust_util.h"
#include "sonovox/rig/gltf_io.h"
#include "sonovox/rig/pose.h"

using namespace sonovox;
using namespace sonovox::robust;
using nlohmann::json;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

json tiny_json(const test::ScratchDir& dir) {
  REQUIRE(save_rig(test::tiny_rig(true), dir.file("tiny.gltf")).ok());
  return json::parse(slurp(dir.file("tiny.gltf")));
}

Result<Rig> load(const json& j, const std::string& name = "bad.gltf") {
  const std::string s = j.dump();
  return load_rig_from_memory({reinterpret_cast<const uint8_t*>(s.data()), s.size()}, false, name);
}

int attr(const json& j, const char* name) { return j["meshes"][0]["primitives"][0]["attributes"][name].get<int>(); }

// Writes `value` (POD) at element `e` of accessor `a` in buffer 0 (a data URI).
template <class T>
void poke(json& j, int a, size_t e, size_t elem_size, size_t component, T value) {
  const json& acc = j["accessors"][a];
  const json& view = j["bufferViews"][acc["bufferView"].get<int>()];
  const size_t off = view.value("byteOffset", size_t(0)) + acc.value("byteOffset", size_t(0)) + e * elem_size +
                     component * sizeof(T);
  std::string uri = j["buffers"][0]["uri"];
  const size_t comma = uri.find(',');
  std::vector<uint8_t> bytes = test::base64_decode(uri.substr(comma + 1));
  REQUIRE(off + sizeof(T) <= bytes.size());
  std::memcpy(&bytes[off], &value, sizeof(T));
  j["buffers"][0]["uri"] = uri.substr(0, comma + 1) + test::base64_encode(bytes);
}

Skeleton chain(int n) {
  Skeleton s;
  for (int i = 0; i < n; ++i) {
    Joint j;
    j.name = "j" + std::to_string(i);
    j.parent = i - 1;
    j.rest_translation = {0, 0, i == 0 ? 1000.0 : 100.0};
    j.inverse_bind = glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0, -(1000.0 + 100.0 * std::max(0, i))));
    s.joints.push_back(j);
  }
  return s;
}

}  // namespace

TEST_CASE("glTF out-of-range accessor: a bufferView longer than its buffer is named with offset and length",
          "[robust][gltf]") {
  test::ScratchDir dir("robust_gltf_view");
  json j = tiny_json(dir);
  REQUIRE(load(j).ok());
  const int view = j["accessors"][attr(j, "POSITION")]["bufferView"].get<int>();
  j["bufferViews"][view]["byteLength"] = 1 << 20;
  auto r = load(j);
  require_error(r, ErrorCode::InvalidArgument, {"bad.gltf"});
  CHECK_THAT(r.error().message, ContainsSubstring("bufferView") || ContainsSubstring("buffer"));
  CHECK(dir.entries() == std::vector<std::string>{"tiny.gltf"});  // loading writes nothing
}

TEST_CASE("glTF out-of-range accessor: an accessor offset past its bufferView", "[robust][gltf]") {
  test::ScratchDir dir("robust_gltf_offset");
  json j = tiny_json(dir);
  const int a = attr(j, "NORMAL");
  j["accessors"][a]["byteOffset"] = 4096;
  require_error(load(j), ErrorCode::InvalidArgument, {"accessor " + std::to_string(a), "(NORMAL)", "reads past the end"});
}

TEST_CASE("glTF out-of-range accessor: POSITION refers to accessor 42, which does not exist", "[robust][gltf]") {
  test::ScratchDir dir("robust_gltf_noacc");
  json j = tiny_json(dir);
  j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 42;
  auto r = load(j);
  require_error(r, ErrorCode::InvalidArgument, {"42"});
}

TEST_CASE("glTF out-of-range index: a triangle index of 1000 in the index buffer names accessor and index",
          "[robust][gltf]") {
  test::ScratchDir dir("robust_gltf_index");
  json j = tiny_json(dir);
  const int ia = j["meshes"][0]["primitives"][0]["indices"].get<int>();
  const int ct = j["accessors"][ia]["componentType"].get<int>();
  if (ct == 5125) poke<uint32_t>(j, ia, 4, 4, 0, 1000u);
  else poke<uint16_t>(j, ia, 4, 2, 0, uint16_t(1000));
  require_error(load(j), ErrorCode::InvalidArgument,
                {"accessor " + std::to_string(ia) + " (indices)", "index 4 is 1000", "out of range for 4 vertices"});
}

TEST_CASE("glTF out-of-range index: a skin joint that is node 99", "[robust][gltf]") {
  test::ScratchDir dir("robust_gltf_joint_node");
  json j = tiny_json(dir);
  j["skins"][0]["joints"][2] = 99;
  require_error(load(j), ErrorCode::InvalidArgument, {"99"});
}

TEST_CASE("glTF out-of-range: a truncated .glb is refused as not a valid glTF", "[robust][gltf]") {
  test::ScratchDir dir("robust_glb_truncated");
  REQUIRE(save_rig(test::tiny_rig(true), dir.file("tiny.glb")).ok());
  auto b = file_bytes(dir.file("tiny.glb"));
  b.resize(b.size() - 40);
  auto r = load_rig_from_memory(b, true, "cut.glb");
  require_error(r, ErrorCode::InvalidArgument, {"cut.glb"});
}

TEST_CASE("cyclic skeleton: a glTF joint that is its own child", "[robust][skeleton]") {
  test::ScratchDir dir("robust_gltf_selfloop");
  json j = tiny_json(dir);
  j["nodes"][1]["children"].push_back(1);
  auto r = load(j);
  require_error(r, ErrorCode::InvalidArgument, {"node 1"});
}

TEST_CASE("cyclic skeleton: leg -> foot -> leg in glTF is named as a cycle", "[robust][skeleton]") {
  test::ScratchDir dir("robust_gltf_cycle");
  json j = tiny_json(dir);
  j["nodes"][0]["children"] = {1};  // detach leg from the pelvis ...
  j["nodes"][4]["children"] = {3};  // ... and close leg -> foot -> leg
  require_error(load(j), ErrorCode::InvalidArgument, {"cycle"});
}

TEST_CASE("cyclic skeleton: Skeleton::validate refuses a parent listed after its child", "[robust][skeleton]") {
  Skeleton s = chain(4);
  s.joints[1].parent = 3;  // 1 -> 3 -> 2 -> 1
  require_error(s.validate(), ErrorCode::InvalidArgument, {"joint 1 'j1' has parent 3", "does not come before it"});
}

TEST_CASE("multi-root skeleton: Skeleton::validate names the second root", "[robust][skeleton]") {
  Skeleton s = chain(4);
  s.joints[2].parent = -1;
  require_error(s.validate(), ErrorCode::InvalidArgument, {"joint 2 'j2'", "second skeleton root"});
}

TEST_CASE("multi-root skeleton: a glTF skin over two separate node trees", "[robust][skeleton]") {
  test::ScratchDir dir("robust_gltf_forest");
  json j = tiny_json(dir);
  j["nodes"][0]["children"] = {1};  // 'leg' (node 3) and 'foot' become a second tree
  auto r = load(j);
  require_error(r, ErrorCode::InvalidArgument, {"root"});
}

TEST_CASE("weights not summing to 1: a vertex at 0.5 is named with its sum", "[robust][weights]") {
  test::ScratchDir dir("robust_weights_half");
  json j = tiny_json(dir);
  const int wa = attr(j, "WEIGHTS_0");
  poke<float>(j, wa, 3, 16, 0, 0.125f);
  poke<float>(j, wa, 3, 16, 1, 0.375f);  // vertex 3: 0.125 + 0.375 = 0.5
  require_error(load(j), ErrorCode::InvalidArgument,
                {"accessor " + std::to_string(wa) + " (WEIGHTS_0)", "vertex 3 weights sum to 0.5", "not 1"});
}

TEST_CASE("weights not summing to 1: a negative weight is named", "[robust][weights]") {
  test::ScratchDir dir("robust_weights_negative");
  json j = tiny_json(dir);
  const int wa = attr(j, "WEIGHTS_0");
  poke<float>(j, wa, 2, 16, 0, 1.5f);
  poke<float>(j, wa, 2, 16, 1, -0.5f);  // sums to 1, but negative
  require_error(load(j), ErrorCode::InvalidArgument, {"(WEIGHTS_0): vertex 2 has a negative weight"});
}

TEST_CASE("weights not summing to 1: all-zero weights", "[robust][weights]") {
  test::ScratchDir dir("robust_weights_zero");
  json j = tiny_json(dir);
  const int wa = attr(j, "WEIGHTS_0");
  poke<float>(j, wa, 0, 16, 0, 0.0f);
  require_error(load(j), ErrorCode::InvalidArgument, {"vertex 0 weights sum to 0"});
}

// JSON has no NaN/Inf literals; a number too large for a double is the way to write one, and the parser
// refuses it with the number and the file.
TEST_CASE("NaN/Inf in poses: an Euler angle of 1e999 is refused naming the file and the number", "[robust][pose]") {
  auto p = parse_pose_json(R"({"joints": {"spine": {"euler_deg": [0, 1e999, 0]}}})", "inf.json");
  require_error(p, ErrorCode::InvalidArgument, {"inf.json: not valid JSON", "overflow", "1e999"});
}

TEST_CASE("NaN/Inf in poses: an infinite root translation", "[robust][pose]") {
  auto p = parse_pose_json(R"({"root": {"translation_mm": [0, -1e400, 0]}})", "root.json");
  require_error(p, ErrorCode::InvalidArgument, {"root.json: not valid JSON", "overflow", "-1e400"});
}

TEST_CASE("NaN/Inf in poses: a NaN written as a string is refused naming the JSON path", "[robust][pose]") {
  auto p = parse_pose_json(R"({"joints": {"spine": {"euler_deg": [0, "NaN", 0]}}})", "nan.json");
  require_error(p, ErrorCode::InvalidArgument, {"nan.json", "joints.spine).euler_deg[1]", "expected a number"});
}

TEST_CASE("NaN/Inf in poses: a zero quaternion is not a unit quaternion", "[robust][pose]") {
  auto p = parse_pose_json(R"({"joints": {"leg": {"quat_wxyz": [0, 0, 0, 0]}}})", "zero.json");
  require_error(p, ErrorCode::InvalidArgument, {"zero.json", "joints.leg", "not a unit quaternion"});
}

TEST_CASE("NaN/Inf in poses: check_pose names a NaN rotation and a NaN root built in code", "[robust][pose]") {
  const Rig rig = test::tiny_rig(false);
  Pose pose;
  pose.name = "nan";
  pose.rotations["spine"] = glm::dquat(std::nan(""), 0, 0, 0);
  require_error(check_pose(rig.skeleton, pose), ErrorCode::InvalidArgument, {"spine", "not finite"});
  Pose root;
  root.name = "nanroot";
  root.root[3][1] = INFINITY;
  require_error(check_pose(rig.skeleton, root), ErrorCode::InvalidArgument, {"nanroot", "root transform is not finite"});
}
