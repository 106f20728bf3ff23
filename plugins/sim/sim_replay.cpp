// Input replay files (format in sim_replay.h).
#include "sim_replay.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

namespace sonovox::sim {

Result<std::vector<ReplayEvent>> parse_replay(const std::string& text, const std::string& origin) {
  static const std::set<std::string> kKeys = {"W", "A", "S", "D", "Q", "E", "R", "F", "T", "G", "Z", "X", "B",
                                              "LEFT", "RIGHT", "UP", "DOWN", "SHIFT", "CTRL"};
  std::vector<ReplayEvent> out;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (auto c = line.find('#'); c != std::string::npos) line.resize(c);
    std::istringstream ls(line);
    ReplayEvent e;
    e.line = n;
    if (!(ls >> e.frame)) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      return fail(ErrorCode::InvalidArgument, origin, ":", n, ": expected a frame number, got '", line, "'");
    }
    if (e.frame < 0) return fail(ErrorCode::InvalidArgument, origin, ":", n, ": negative frame ", e.frame);
    if (!(ls >> e.type)) return fail(ErrorCode::InvalidArgument, origin, ":", n, ": missing event after the frame");
    bool ok = true;
    if (e.type == "key_down" || e.type == "key_up" || e.type == "key") {
      ok = bool(ls >> e.name);
      if (ok && !kKeys.count(e.name)) {
        return fail(ErrorCode::InvalidArgument, origin, ":", n, ": unknown key '", e.name, "'");
      }
    } else if (e.type == "mouse") {
      ok = bool(ls >> e.x >> e.y);
    } else if (e.type == "button") {
      ok = bool(ls >> e.button >> e.name) && e.button >= 0 && e.button <= 2 && (e.name == "down" || e.name == "up");
    } else if (e.type == "scroll") {
      ok = bool(ls >> e.y);
    } else if (e.type == "screenshot" || e.type == "pose") {
      ok = bool(ls >> e.name);
    } else if (e.type == "mapping") {
      ok = bool(ls >> e.name) && (e.name == "sphere" || e.name == "hull" || e.name == "inverse");
    } else if (e.type == "breath_period") {
      ok = bool(ls >> e.x) && e.x > 0;
    } else if (e.type != "quit") {
      return fail(ErrorCode::InvalidArgument, origin, ":", n, ": unknown event '", e.type, "'");
    }
    if (!ok) return fail(ErrorCode::InvalidArgument, origin, ":", n, ": bad arguments for '", e.type, "'");
    out.push_back(e);
  }
  std::stable_sort(out.begin(), out.end(), [](const ReplayEvent& a, const ReplayEvent& b) { return a.frame < b.frame; });
  return out;
}

Result<std::vector<ReplayEvent>> load_replay(const std::string& path) {
  std::ifstream f(path);
  if (!f) return fail(ErrorCode::NotFound, "replay file '", path, "' cannot be opened");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_replay(ss.str(), path);
}

}  // namespace sonovox::sim
