// Probe options shared by scan, render and sim.
#include "probe_options.h"

#include <cmath>
#include <sstream>

namespace sonovox::cli {

const std::vector<std::string>& probe_option_names() {
  static const std::vector<std::string> names = {
      "--probe", "--at", "--beam", "--lateral", "--depth-mm", "--frequency-mhz", "--bandwidth", "--aperture-mm",
      "--slice-thickness-mm", "--gain-db", "--tgc", "--dynamic-range-db", "--focal-depth-mm", "--lines",
      "--samples", "--seed", "--image"};
  return names;
}

Result<uint32_t> parse_count(const std::string& option, const std::string& text) {
  auto v = parse_number(option, text);
  if (!v) return v.error();
  if (*v < 0 || *v > 1e9 || std::floor(*v) != *v) {
    return fail(ErrorCode::InvalidArgument, option, " must be a non-negative integer, got '", text, "'");
  }
  return uint32_t(*v);
}

Status parse_tgc(const std::string& text, std::array<double, 8>& out) {
  std::stringstream ss(text);
  std::string item;
  size_t n = 0;
  while (std::getline(ss, item, ',')) {
    if (n == 8) break;
    auto v = parse_number("--tgc", item);
    if (!v) return v.error();
    out[n++] = *v;
  }
  if (n != 8 || std::getline(ss, item, ',')) {
    return fail(ErrorCode::InvalidArgument, "--tgc needs exactly 8 comma-separated dB values, got '", text, "'");
  }
  return ok_status();
}

Status apply_probe_options(const Args& a, ProbeDesc& p) {
  struct Num { const char* name; double* dst; };
  for (const Num& o : {Num{"--depth-mm", &p.depth_mm}, Num{"--frequency-mhz", &p.frequency_mhz},
                       Num{"--bandwidth", &p.bandwidth}, Num{"--aperture-mm", &p.aperture_mm},
                       Num{"--slice-thickness-mm", &p.slice_thickness_mm}, Num{"--gain-db", &p.gain_db},
                       Num{"--dynamic-range-db", &p.dynamic_range_db}, Num{"--focal-depth-mm", &p.focal_depth_mm}}) {
    if (const std::string* s = a.value(o.name)) {
      auto v = parse_number(o.name, *s);
      if (!v) return v.error();
      *o.dst = *v;
    }
  }
  struct Count { const char* name; uint32_t* dst; };
  for (const Count& o : {Count{"--lines", &p.lines}, Count{"--samples", &p.samples}, Count{"--seed", &p.seed}}) {
    if (const std::string* s = a.value(o.name)) {
      auto v = parse_count(o.name, *s);
      if (!v) return v.error();
      *o.dst = *v;
    }
  }
  if (const std::string* s = a.value("--tgc")) {
    if (Status st = parse_tgc(*s, p.tgc_db); !st) return st;
  }
  if (const std::string* s = a.value("--image")) {
    auto v = parse_size("--image", *s);
    if (!v) return v.error();
    p.image_width = uint32_t(v->x);
    p.image_height = uint32_t(v->y);
  }
  return validate(p);
}

Result<ProbeDesc> probe_from_args(const Args& a) {
  auto type = parse_probe_type(a.value("--probe") ? *a.value("--probe") : "convex");
  if (!type) return type.error();
  ProbeDesc probe = probe_preset(*type);
  SVX_TRY(apply_probe_options(a, probe));
  return probe;
}

Result<ProbePlacement> placement_from_args(const Args& a) {
  ProbePlacement at;
  struct Vec { const char* name; glm::dvec3* dst; };
  for (const Vec& o : {Vec{"--at", &at.position_mm}, Vec{"--beam", &at.beam}, Vec{"--lateral", &at.lateral}}) {
    const std::string* s = a.value(o.name);
    if (!s) return fail(ErrorCode::InvalidArgument, "the probe needs --at, --beam and --lateral (", o.name, " missing)");
    auto v = parse_vec3(o.name, *s);
    if (!v) return v.error();
    *o.dst = *v;
  }
  SVX_TRY(validate(at));
  return at;
}

}  // namespace sonovox::cli
