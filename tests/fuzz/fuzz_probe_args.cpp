// Fuzz target: the probe/scan parameter parser of `sonovox scan` (plugins/cli/probe_options.cpp over
// cli_util.cpp's parse_args). The input is split at whitespace into argv; a probe and placement that parse
// must validate and give a finite fan and finite scan lines.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "cli_util.h"
#include "probe_options.h"
#include "sonovox/ultrasound/probe.h"

namespace {
bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sonovox;
  if (size > 4096) return 0;
  std::vector<std::string> tokens = {"sonovox", "scan"};
  std::string cur;
  for (size_t i = 0; i < size; ++i) {
    const char c = char(data[i]);
    if (c == ' ' || c == '\n' || c == '\t' || c == '\0') {
      if (!cur.empty()) tokens.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) tokens.push_back(cur);
  std::vector<char*> argv;
  for (auto& t : tokens) argv.push_back(t.data());
  argv.push_back(nullptr);
  // The parsers on their own, on every token.
  for (size_t i = 2; i < tokens.size(); ++i) {
    (void)cli::parse_vec3("--at", tokens[i]);
    (void)cli::parse_number("--depth-mm", tokens[i]);
    (void)cli::parse_size("--image", tokens[i]);
    (void)cli::parse_count("--lines", tokens[i]);
    std::array<double, 8> tgc{};
    (void)cli::parse_tgc(tokens[i], tgc);
  }
  std::vector<std::string> options = cli::probe_option_names();
  options.push_back("--out");
  auto args = cli::parse_args(int(tokens.size()), argv.data(), 2, {"--snap-to-skin", "--json"}, options);
  if (!args.ok()) return 0;
  auto probe = cli::probe_from_args(*args);
  auto placement = cli::placement_from_args(*args);
  if (!probe.ok() || !placement.ok()) return 0;
  if (!validate(*probe, *placement).ok()) std::abort();  // both were validated on their own
  const FanGeometry fan = fan_geometry(*probe);
  if (!std::isfinite(fan.mm_per_px) || fan.mm_per_px <= 0) std::abort();
  const ProbeFrame frame = make_probe_frame(*placement);
  if (!finite(frame.beam) || !finite(frame.lateral) || !finite(frame.elevation)) std::abort();
  for (uint32_t line : {0u, probe->lines / 2, probe->lines - 1}) {
    const ScanLine l = scan_line(*probe, frame, line);
    if (!finite(l.origin_mm) || !finite(l.direction)) std::abort();
  }
  return 0;
}
