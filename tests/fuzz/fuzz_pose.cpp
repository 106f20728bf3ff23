// Fuzz target: the pose JSON parser. A parsed pose must survive pose_to_json -> parse_pose_json, and is
// checked against the phantom's rig (unknown joints and limits are errors, never crashes).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sonovox/rig/pose.h"
#include "sonovox/rig/posed_body.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sonovox;
  static const Rig rig = [] {
    auto r = load_rig_spec("phantom");
    if (!r.ok()) std::abort();
    return std::move(r).value();
  }();
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto pose = parse_pose_json(text, "fuzz.json");
  if (!pose.ok()) return 0;
  for (const auto& [name, q] : pose->rotations) {
    if (!std::isfinite(q.w) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) std::abort();
  }
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(pose->root[c][r])) std::abort();
  auto again = parse_pose_json(pose_to_json(*pose), "fuzz.json (round trip)");
  if (!again.ok() || again->rotations.size() != pose->rotations.size()) std::abort();
  (void)check_pose(rig.skeleton, *pose);
  return 0;
}
