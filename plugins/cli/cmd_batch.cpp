// sonovox batch BODY [--rig R] (--plan PLAN.jsonl | --random N --seed S) --out DIR [--shard I/N] [--resume]
//               [--mapping inverse|hull|sphere] [--breath-model organ|bone|none] [--pose P] [--breath PHASE]
//               [--poses a,b,...] [--lines N --samples M --image W,H]
// Labelled datasets: per frame the B-mode PNG, the pixel-aligned label PNG and a JSON record (probe pose and
// parameters, body pose, breath phase, seed), and an index of the shard's frames. Every file appears
// atomically (sonovox/atomic_file.h); a frame is finished when its record exists, so --resume after a
// kill skips finished frames and redoes the rest (temporaries of a killed run are never read). --shard I/N
// keeps the frames whose plan index is I modulo N, so N machines split a plan with no coordination.
// Uses the engine through its public C++ API only (the C ABI in plugins/capi is a layer over the same API).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "sonovox/atomic_file.h"
#include "rig_options.h"
#include "sonovox/gpu/gpu.h"
#include "sonovox/session/scan_session.h"
#include "sonovox/ultrasound/frame_io.h"
#include "sonovox/volume/body.h"

namespace sonovox::cli {
namespace batch_internal {

using json = nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: sonovox batch BODY [--rig R] (--plan PLAN.jsonl | --random N --seed S) --out DIR [--shard I/N] "
    "[--resume] [--mapping inverse|hull|sphere] [--breath-model organ|bone|none] [--pose P] [--breath PHASE] "
    "[--poses a,b,...] [--lines N --samples M --image W,H]";

// The shipped poses random plans draw from (assets/poses); --poses overrides.
constexpr const char* kDefaultPoses = "rest,arms_raised_90,arm_forward,torso_twist_30,knee_bent_60";

struct FrameSpec {
  uint64_t index = 0;  // position in the plan (shards split on it)
  std::string id;      // file stem
  ProbeDesc probe;
  ProbePlacement at;
  bool snap = true;
  std::string pose = "rest";
  double breath_phase = 0.0;
  std::string region;  // random plans: abdomen | flank | chest | neck | thigh
};

json v3(const glm::dvec3& v) { return json::array({v.x, v.y, v.z}); }

json probe_json(const ProbeDesc& p) {
  return {{"type", to_string(p.type)}, {"radius_mm", p.radius_mm}, {"field_of_view_deg", p.field_of_view_deg},
          {"width_mm", p.width_mm}, {"aperture_mm", p.aperture_mm}, {"depth_mm", p.depth_mm},
          {"frequency_mhz", p.frequency_mhz}, {"bandwidth", p.bandwidth}, {"gain_db", p.gain_db}, {"tgc_db", p.tgc_db},
          {"dynamic_range_db", p.dynamic_range_db}, {"focal_depth_mm", p.focal_depth_mm}, {"lines", p.lines},
          {"samples", p.samples}, {"slice_thickness_mm", p.slice_thickness_mm},
          {"elevation_samples", p.elevation_samples}, {"seed", p.seed},
          {"image_size", {p.image_width, p.image_height}}};
}

json spec_json(const FrameSpec& f) {
  json j = {{"id", f.id}, {"index", f.index}, {"probe", probe_json(f.probe)},
            {"placement", {{"position_mm", v3(f.at.position_mm)}, {"beam", v3(f.at.beam)},
                           {"lateral", v3(f.at.lateral)}, {"snap_to_skin", f.snap}}},
            {"pose", f.pose}, {"breath_phase", f.breath_phase}, {"seed", f.probe.seed}};
  if (!f.region.empty()) j["region"] = f.region;
  return j;
}

Result<glm::dvec3> json_vec3(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) return fail(ErrorCode::InvalidArgument, where, ": expected [x, y, z]");
  glm::dvec3 v;
  for (int k = 0; k < 3; ++k) {
    if (!j[k].is_number()) return fail(ErrorCode::InvalidArgument, where, ": expected numbers");
    v[k] = j[k].get<double>();
  }
  return v;
}

Status apply_probe_json(const json& j, ProbeDesc& p, const std::string& where) {
  if (!j.is_object()) return fail(ErrorCode::InvalidArgument, where, ": expected an object");
  if (j.contains("type")) {
    auto t = parse_probe_type(j["type"].is_string() ? j["type"].get<std::string>() : "?");
    if (!t) return fail(ErrorCode::InvalidArgument, where, ".type: ", t.error().message);
    p = probe_preset(*t);
  }
  struct D { const char* key; double* dst; };
  const D doubles[] = {{"radius_mm", &p.radius_mm}, {"field_of_view_deg", &p.field_of_view_deg},
                       {"width_mm", &p.width_mm}, {"aperture_mm", &p.aperture_mm}, {"depth_mm", &p.depth_mm},
                       {"frequency_mhz", &p.frequency_mhz}, {"bandwidth", &p.bandwidth}, {"gain_db", &p.gain_db},
                       {"dynamic_range_db", &p.dynamic_range_db}, {"focal_depth_mm", &p.focal_depth_mm},
                       {"slice_thickness_mm", &p.slice_thickness_mm}};
  struct U { const char* key; uint32_t* dst; };
  const U uints[] = {{"lines", &p.lines}, {"samples", &p.samples}, {"elevation_samples", &p.elevation_samples},
                     {"seed", &p.seed}};
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const std::string at = where + "." + k;
    bool known = k == "type";
    for (const D& d : doubles) {
      if (k == d.key) {
        if (!it->is_number()) return fail(ErrorCode::InvalidArgument, at, ": expected a number");
        *d.dst = it->get<double>();
        known = true;
      }
    }
    for (const U& u : uints) {
      if (k == u.key) {
        if (!it->is_number_unsigned()) return fail(ErrorCode::InvalidArgument, at, ": expected a non-negative integer");
        *u.dst = it->get<uint32_t>();
        known = true;
      }
    }
    if (k == "tgc_db") {
      if (!it->is_array() || it->size() != 8) return fail(ErrorCode::InvalidArgument, at, ": expected 8 numbers");
      for (int b = 0; b < 8; ++b) p.tgc_db[b] = (*it)[b].get<double>();
      known = true;
    }
    if (k == "image_size") {
      if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number_unsigned() || !(*it)[1].is_number_unsigned()) {
        return fail(ErrorCode::InvalidArgument, at, ": expected [width, height]");
      }
      p.image_width = (*it)[0].get<uint32_t>();
      p.image_height = (*it)[1].get<uint32_t>();
      known = true;
    }
    if (!known) return fail(ErrorCode::InvalidArgument, at, ": unknown probe parameter");
  }
  if (Status st = validate(p); !st) return fail(ErrorCode::InvalidArgument, where, ": ", st.error().message);
  return ok_status();
}

bool safe_id(const std::string& id) {
  if (id.empty() || id.size() > 128 || id[0] == '.') return false;
  for (char c : id) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') return false;
  }
  return true;
}

std::string default_id(uint64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06llu", static_cast<unsigned long long>(index));
  return buf;
}

// `defaults`: the pose and breath phase of a line that names none (--pose, --breath).
Result<FrameSpec> parse_plan_line(const std::string& text, uint64_t index, const std::string& where,
                                  const FrameSpec& defaults) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return fail(ErrorCode::InvalidArgument, where, ": not a JSON object");
  FrameSpec f;
  f.index = index;
  f.pose = defaults.pose;
  f.breath_phase = defaults.breath_phase;
  f.probe = probe_preset(ProbeType::Convex);
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    if (k != "id" && k != "probe" && k != "placement" && k != "pose" && k != "breath_phase" && k != "seed" &&
        k != "region") {
      return fail(ErrorCode::InvalidArgument, where, ": unknown key '", k,
                  "' (expected id, probe, placement, pose, breath_phase, seed, region)");
    }
  }
  f.id = j.contains("id") ? (j["id"].is_string() ? j["id"].get<std::string>() : j["id"].dump()) : default_id(index);
  if (!safe_id(f.id)) return fail(ErrorCode::InvalidArgument, where, ".id '", f.id, "': use letters, digits, _ - .");
  if (j.contains("probe")) {
    SVX_TRY(apply_probe_json(j["probe"], f.probe, where + ".probe"));
  }
  if (j.contains("seed")) {
    if (!j["seed"].is_number_unsigned()) return fail(ErrorCode::InvalidArgument, where, ".seed: expected an integer");
    f.probe.seed = j["seed"].get<uint32_t>();
  }
  if (!j.contains("placement") || !j["placement"].is_object()) {
    return fail(ErrorCode::InvalidArgument, where, ": needs \"placement\": {position_mm, beam, lateral[, snap_to_skin]}");
  }
  const json& pl = j["placement"];
  for (const char* key : {"position_mm", "beam", "lateral"}) {
    if (!pl.contains(key)) return fail(ErrorCode::InvalidArgument, where, ".placement: missing ", key);
  }
  auto pos = json_vec3(pl["position_mm"], where + ".placement.position_mm");
  auto beam = json_vec3(pl["beam"], where + ".placement.beam");
  auto lat = json_vec3(pl["lateral"], where + ".placement.lateral");
  if (!pos) return pos.error();
  if (!beam) return beam.error();
  if (!lat) return lat.error();
  f.at = {*pos, *beam, *lat};
  if (Status st = validate(f.at); !st) return fail(ErrorCode::InvalidArgument, where, ".placement: ", st.error().message);
  f.snap = pl.value("snap_to_skin", true);
  if (j.contains("pose")) {
    if (!j["pose"].is_string()) return fail(ErrorCode::InvalidArgument, where, ".pose: expected a name or path");
    f.pose = j["pose"].get<std::string>();
  }
  if (j.contains("breath_phase")) {
    if (!j["breath_phase"].is_number() || !std::isfinite(j["breath_phase"].get<double>())) {
      return fail(ErrorCode::InvalidArgument, where, ".breath_phase: expected a finite number");
    }
    f.breath_phase = j["breath_phase"].get<double>();
  }
  if (j.contains("region") && j["region"].is_string()) f.region = j["region"].get<std::string>();
  return f;
}

Result<std::vector<FrameSpec>> read_plan(const std::string& path, const FrameSpec& defaults) {
  std::ifstream in(path);
  if (!in) return fail(ErrorCode::NotFound, "--plan ", path, ": cannot open");
  std::vector<FrameSpec> plan;
  std::string line;
  int line_no = 0;
  std::set<std::string> ids;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto f = parse_plan_line(line, plan.size(), path + ":" + std::to_string(line_no), defaults);
    if (!f) return f.error();
    if (!ids.insert(f->id).second) return fail(ErrorCode::InvalidArgument, path, ":", line_no, ": duplicate id '", f->id, "'");
    plan.push_back(std::move(*f));
  }
  if (plan.empty()) return fail(ErrorCode::InvalidArgument, "--plan ", path, ": no frames");
  return plan;
}

// ---- random plans -----------------------------------------------------------------------------------
// A counter-based generator: frame i's draws depend only on (seed, i), so shards and resumed runs make
// the same frames in any order.
struct Rng {
  uint64_t s;
  uint64_t next() {  // splitmix64
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * double(next() >> 11) * 0x1.0p-53; }
  size_t pick(size_t n) { return size_t(next() % n); }
};

struct BodyFrame {
  glm::dvec3 lo{0.0}, hi{0.0};
  double height() const { return hi.z - lo.z; }
};

// The centroid (x, y) of the body's cross-section at height z, optionally only the part with y on one side
// of `y_split` (side -1: y < split, +1: y > split). Sampled on a 6 mm grid.
std::optional<glm::dvec2> section_centroid(const LabelVolume& body, const BodyFrame& b, double z, int side = 0,
                                           double y_split = 0.0) {
  glm::dvec2 sum(0.0);
  double n = 0;
  for (double x = b.lo.x; x <= b.hi.x; x += 6.0) {
    for (double y = b.lo.y; y <= b.hi.y; y += 6.0) {
      if (side < 0 && y >= y_split) continue;
      if (side > 0 && y <= y_split) continue;
      if (body.label_at_world({x, y, z}) != 0) {
        sum += glm::dvec2(x, y);
        n += 1;
      }
    }
  }
  if (n < 4) return std::nullopt;
  return sum / n;
}

glm::dvec3 tilt(const glm::dvec3& beam, double max_deg, Rng& rng) {
  const glm::dvec3 ref = std::abs(beam.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
  const glm::dvec3 u = glm::normalize(glm::cross(beam, ref));
  const glm::dvec3 v = glm::cross(beam, u);
  const double a = glm::radians(rng.uniform(0.0, max_deg));
  const double phi = rng.uniform(0.0, 6.283185307179586);
  return glm::normalize(std::cos(a) * beam + std::sin(a) * (std::cos(phi) * u + std::sin(phi) * v));
}

// One random frame: region, probe, placement on the skin (checked on the rest body), pose, breath phase.
Result<FrameSpec> random_frame(const LabelVolume& body, const BodyFrame& b, uint64_t seed, uint64_t index,
                               const std::vector<std::string>& poses, bool posable, const ProbeDesc& overrides,
                               bool override_lines, bool override_samples, bool override_image,
                               const std::optional<double>& fixed_breath) {
  Rng rng{seed * 0xD1B54A32D192ED03ull + index * 0x9E3779B97F4A7C15ull + 1};
  const char* regions[] = {"abdomen", "flank", "chest", "neck", "thigh"};
  const double H = b.height();
  const double cy = 0.5 * (b.lo.y + b.hi.y);
  for (int attempt = 0; attempt < 32; ++attempt) {
    FrameSpec f;
    f.index = index;
    f.id = default_id(index);
    f.region = regions[rng.pick(5)];
    glm::dvec3 beam(-1, 0, 0);  // from anterior, into the body
    double z = 0;
    int side = 0;
    ProbeType type = ProbeType::Convex;
    double depth = 160;
    if (f.region == "abdomen") {
      z = b.lo.z + H * rng.uniform(0.54, 0.66); beam = tilt(beam, 25, rng); depth = rng.uniform(140, 180);
    } else if (f.region == "flank") {
      z = b.lo.z + H * rng.uniform(0.57, 0.66);
      side = rng.pick(2) ? 1 : -1;
      beam = tilt(glm::dvec3(0, -side, 0), 20, rng);  // from the body's side toward the midline
      depth = rng.uniform(140, 180);
    } else if (f.region == "chest") {
      z = b.lo.z + H * rng.uniform(0.69, 0.75); beam = tilt(beam, 20, rng); type = ProbeType::Phased;
      depth = rng.uniform(120, 160);
    } else if (f.region == "neck") {
      z = b.lo.z + H * rng.uniform(0.83, 0.86); beam = tilt(beam, 15, rng); type = ProbeType::Linear;
      depth = rng.uniform(35, 50);
    } else {  // thigh
      z = b.lo.z + H * rng.uniform(0.30, 0.42);
      side = rng.pick(2) ? 1 : -1;
      beam = tilt(beam, 20, rng); type = ProbeType::Linear; depth = rng.uniform(40, 60);
    }
    auto c = section_centroid(body, b, z, f.region == "thigh" ? side : 0, cy);
    if (!c) continue;
    glm::dvec3 target(c->x, c->y, z);
    if (f.region == "abdomen" || f.region == "chest") target.y += rng.uniform(-0.2, 0.2) * (b.hi.y - b.lo.y) * 0.5;
    if (f.region == "flank") target.x += rng.uniform(-30, 30);
    const double reach = glm::length(b.hi - b.lo);
    f.probe = probe_preset(type);
    f.probe.depth_mm = depth;
    f.probe.gain_db = rng.uniform(-3, 3);
    f.probe.seed = uint32_t(rng.next() >> 32);
    if (override_lines) f.probe.lines = overrides.lines;
    if (override_samples) f.probe.samples = overrides.samples;
    if (override_image) {
      f.probe.image_width = overrides.image_width;
      f.probe.image_height = overrides.image_height;
    }
    // Lateral: the image plane turned about the beam (sagittal ... transverse), from the body's up axis.
    const glm::dvec3 up(0, 0, 1);
    const glm::dvec3 l0 = glm::normalize(up - glm::dot(up, beam) * beam);
    const double psi = glm::radians(rng.uniform(-90.0, 90.0));
    f.at = {target - reach * beam, beam, std::cos(psi) * l0 + std::sin(psi) * glm::cross(beam, l0)};
    f.snap = true;
    auto snapped = snap_to_skin(body, f.at, 2 * reach);  // the ray must meet the skin (rest body)
    if (!snapped) continue;
    // The skin point must lead straight into the target's body part: no air on the way (an arm hanging
    // beside the flank, or the other leg, would put a gap of air in the image).
    bool through_tissue = true;
    const double to_target = glm::dot(target - snapped->position_mm, beam);
    for (double t = 2.0; t < to_target && through_tissue; t += 2.0) {
      through_tissue = body.label_at_world(snapped->position_mm + t * beam) != 0;
    }
    if (!through_tissue) continue;
    f.at.position_mm = snapped->position_mm - 50.0 * beam;  // start 50 mm out; snapped again when scanned
    if (posable && !poses.empty()) {
      f.pose = poses[rng.pick(poses.size())];
      f.breath_phase = rng.uniform(0.0, 1.0);
      if (fixed_breath) f.breath_phase = *fixed_breath;  // drawn all the same: frame i's other draws stay
    }
    SVX_TRY(validate(f.probe));
    return f;
  }
  return fail(ErrorCode::NotFound, "random frame ", index, ": no skin found in 32 tries (is the body a whole body?)");
}

// ---- progress -----------------------------------------------------------------------------------------
class Progress {
 public:
  explicit Progress(uint64_t total) : total_(total), tty_(::isatty(STDERR_FILENO)), t0_(Clock::now()), last_(t0_) {}
  void update(uint64_t done, uint64_t rendered) {
    const auto now = Clock::now();
    if (!tty_ && done != total_ && now - last_ < std::chrono::seconds(10)) return;
    last_ = now;
    const double s = std::chrono::duration<double>(now - t0_).count();
    const double fps = s > 0 ? rendered / s : 0.0;
    const double eta = fps > 0 ? (total_ - done) / fps : 0.0;
    std::fprintf(stderr, "%sbatch %llu/%llu frames  %.2f frames/s  ETA %d:%02d:%02d%s", tty_ ? "\r" : "",
                 static_cast<unsigned long long>(done), static_cast<unsigned long long>(total_), fps, int(eta / 3600),
                 int(eta / 60) % 60, int(eta) % 60, tty_ ? "   " : "\n");
    std::fflush(stderr);
    drawn_ = tty_;
  }
  ~Progress() {
    if (drawn_) std::fprintf(stderr, "\n");
  }

 private:
  using Clock = std::chrono::steady_clock;
  uint64_t total_;
  bool tty_;
  bool drawn_ = false;
  Clock::time_point t0_, last_;
};

// ---- the posed body -------------------------------------------------------------------------------------
// The frames' poses, loaded once; the session poses the body per frame (identity at rest).
struct Posing {
  BreathModel breath_model = BreathModel::OrganMotion;
  std::map<std::string, Pose> poses;

  Status apply(ScanSession& session, const FrameSpec& f) {
    Pose rest;
    const Pose* pose = &rest;
    if (f.pose != "rest" || session.has_rig()) {
      auto it = poses.find(f.pose);
      if (it == poses.end()) {
        auto p = load_pose_spec(f.pose);
        if (!p) return fail(p.error().code, "frame ", f.id, ": ", p.error().message);
        it = poses.emplace(f.pose, std::move(*p)).first;
      }
      pose = &it->second;
    }
    if (Status st = session.set_pose(*pose, {.phase = f.breath_phase, .model = breath_model}); !st) {
      return fail(st.error().code, "frame ", f.id, ": ", st.error().message);
    }
    return ok_status();
  }
};

Result<std::pair<uint32_t, uint32_t>> parse_shard(const std::string& text) {
  unsigned i = 0, n = 0;
  char slash = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%u%c%u%c", &i, &slash, &n, &extra) != 3 || slash != '/' || n == 0 || i >= n) {
    return fail(ErrorCode::InvalidArgument, "--shard '", text, "': expected I/N with 0 <= I < N (e.g. 3/16)");
  }
  return std::pair<uint32_t, uint32_t>{i, n};
}

}  // namespace batch_internal

int cmd_batch(int argc, char** argv) {
  using namespace batch_internal;
  std::vector<std::string> options = {"--plan", "--random", "--seed", "--out", "--shard", "--poses", "--lines",
                                      "--samples", "--image"};
  options.insert(options.end(), kRigOptions.begin(), kRigOptions.end());
  auto args = parse_args(argc, argv, 2, {"--resume"}, options);
  if (!args) return report("batch", args.error());
  const Args& a = *args;
  if (a.positional.size() != 1 || !a.value("--out") || (a.value("--plan") != nullptr) == (a.value("--random") != nullptr)) {
    return report("batch", fail(ErrorCode::InvalidArgument, kUsage));
  }
  if (a.value("--random") && !a.value("--seed")) return report("batch", fail(ErrorCode::InvalidArgument, "--random needs --seed S"));
  uint32_t shard = 0, shards = 1;
  if (const std::string* s = a.value("--shard")) {
    auto sh = parse_shard(*s);
    if (!sh) return report("batch", sh.error());
    std::tie(shard, shards) = *sh;
  }
  auto rig_request = parse_rig_options(a, a.positional[0]);  // the options every body command takes
  if (!rig_request) return report("batch", rig_request.error());
  Posing posing;
  posing.breath_model = rig_request->breath.model;
  FrameSpec defaults;  // a plan line without pose / breath_phase; every random frame with --pose / --breath
  if (!rig_request->pose.empty()) defaults.pose = rig_request->pose;
  std::optional<double> fixed_breath;
  if (a.value("--breath")) fixed_breath = defaults.breath_phase = rig_request->breath.phase;
  ProbeDesc overrides = probe_preset(ProbeType::Convex);
  auto count_opt = [&](const char* name, uint32_t& dst) -> Status {
    if (const std::string* s = a.value(name)) {
      auto v = parse_number(name, *s);
      if (!v) return v.error();
      if (*v < 1 || *v > 1e6 || std::floor(*v) != *v) return fail(ErrorCode::InvalidArgument, name, " must be a positive integer");
      dst = uint32_t(*v);
    }
    return ok_status();
  };
  if (Status st = count_opt("--lines", overrides.lines); !st) return report("batch", st.error());
  if (Status st = count_opt("--samples", overrides.samples); !st) return report("batch", st.error());
  if (const std::string* s = a.value("--image")) {
    auto v = parse_size("--image", *s);
    if (!v) return report("batch", v.error());
    overrides.image_width = uint32_t(v->x);
    overrides.image_height = uint32_t(v->y);
  }

  std::vector<FrameSpec> plan;
  std::string plan_desc;
  if (const std::string* p = a.value("--plan")) {
    auto r = read_plan(*p, defaults);
    if (!r) return report("batch", r.error());
    plan = std::move(*r);
    plan_desc = *p;
  }
  auto body = load_body_with_progress(a.positional[0]);
  if (!body) return report("batch", body.error());
  std::optional<PosedBody> posed_body;  // handed to the scan session once the GPU is up
  if (rig_request->active()) {
    auto rig = load_rig_spec(rig_request->rig);
    if (!rig) return report("batch", rig.error());
    auto posed = PosedBody::create(*body, std::move(*rig));
    if (!posed) return report("batch", posed.error());
    posed_body.emplace(std::move(*posed));
  }

  // The plan, then this shard's part of it.
  if (!plan.empty()) {
    // read before the body was loaded (fail fast)
  } else {
    auto n = parse_number("--random", *a.value("--random"));
    auto seed = parse_number("--seed", *a.value("--seed"));
    if (!n) return report("batch", n.error());
    if (!seed) return report("batch", seed.error());
    if (*n < 1 || *n > 1e9 || std::floor(*n) != *n) return report("batch", fail(ErrorCode::InvalidArgument, "--random N: a positive integer"));
    if (*seed < 0 || std::floor(*seed) != *seed) return report("batch", fail(ErrorCode::InvalidArgument, "--seed S: a non-negative integer"));
    std::vector<std::string> poses;
    if (a.value("--pose") && a.value("--poses")) {
      return report("batch", fail(ErrorCode::InvalidArgument, "give --pose P (every frame) or --poses a,b,... (drawn), not both"));
    }
    std::stringstream ss(a.value("--pose") ? rig_request->pose : a.value("--poses") ? *a.value("--poses") : kDefaultPoses);
    for (std::string item; std::getline(ss, item, ',');) {
      if (item.empty()) continue;
      if (posed_body) {
        auto pose = load_pose_spec(item);
        if (!pose) return report("batch", pose.error());
        posing.poses.emplace(item, std::move(*pose));
      }
      poses.push_back(item);
    }
    const IndexBox box = body->active_bbox();
    const BodyFrame bf{body->index_to_world(glm::dvec3(box.min) - 0.5), body->index_to_world(glm::dvec3(box.max) + 0.5)};
    for (uint64_t i = shard; i < uint64_t(*n); i += shards) {  // only this shard's frames are drawn
      auto f = random_frame(*body, bf, uint64_t(*seed), i, poses, posed_body.has_value(), overrides,
                            a.value("--lines"), a.value("--samples"), a.value("--image"), fixed_breath);
      if (!f) return report("batch", f.error());
      plan.push_back(std::move(*f));
    }
    plan_desc = "random " + *a.value("--random") + " seed " + *a.value("--seed");
  }
  std::vector<const FrameSpec*> mine;
  for (const FrameSpec& f : plan) {
    if (f.index % shards == shard) mine.push_back(&f);
  }
  // A frame that needs a rig fails the run before any frame is written, not when its turn comes.
  for (const FrameSpec* f : mine) {
    const double phase = f->breath_phase - std::floor(f->breath_phase);
    if (!posed_body && (f->pose != "rest" || phase != 0.0)) {
      return report("batch", fail(ErrorCode::InvalidArgument, "frame ", f->id, ": pose '", f->pose, "' / breath phase ",
                                  f->breath_phase, " need a rig (--rig RIG.gltf|phantom|austinman)"));
    }
    if (posed_body && !posing.poses.count(f->pose)) {
      auto p = load_pose_spec(f->pose);
      if (!p) return report("batch", fail(p.error().code, "frame ", f->id, ": ", p.error().message));
      posing.poses.emplace(f->pose, std::move(*p));
    }
  }

  const fs::path out = *a.value("--out");
  const fs::path frames_dir = out / "frames";
  std::error_code ec;
  fs::create_directories(frames_dir, ec);
  if (ec) return report("batch", fail(ErrorCode::Io, out.string(), ": cannot create the output folder: ", ec.message()));
  const bool resume = a.has("--resume");
  if (resume) {
    // A killed run leaves the temporaries of the frames it was writing ("ID.png.tmp.PID.N"; never read).
    // This shard owns its frames, so it removes theirs (another shard's, perhaps still running, stay).
    std::set<std::string> ids;
    for (const FrameSpec* f : mine) ids.insert(f->id);
    for (const auto& entry : fs::directory_iterator(frames_dir, ec)) {
      const std::string name = entry.path().filename().string();
      const size_t t = name.find(".tmp.");
      if (t == std::string::npos) continue;
      std::string id = name.substr(0, t);
      for (const char* ext : {"_labels.png", ".png", ".json"}) {
        const std::string e(ext);
        if (id.size() > e.size() && id.compare(id.size() - e.size(), e.size(), e) == 0) {
          id.resize(id.size() - e.size());
          break;
        }
      }
      if (ids.count(id)) fs::remove(entry.path(), ec);
    }
  }

  auto ctx = gpu::Context::create();
  if (!ctx) return report("batch", ctx.error());
  auto session = posed_body ? ScanSession::create(*ctx, *body, std::move(*posed_body), rig_request->mapping)
                            : ScanSession::create(*ctx, *body);
  if (!session) return report("batch", session.error());
  posed_body.reset();

  const std::string index_name = shards == 1 ? "index.json"
                                             : "index-" + std::to_string(shard) + "-of-" + std::to_string(shards) + ".json";
  json index_frames = json::array();
  const auto t_loop = std::chrono::steady_clock::now();  // the frame loop (render_seconds in the index)
  double first_frame_s = -1.0;  // until the first frame rendered this run was scanned (pipelines' first use)
  uint64_t rendered = 0, skipped = 0;
  auto write_index = [&](bool complete) -> Status {
    json idx = {{"body", a.positional[0]}, {"rig", rig_request->rig}, {"plan", plan_desc},
                {"shard", {shard, shards}}, {"frames_in_shard", mine.size()}, {"complete", complete},
                {"rendered_this_run", rendered}, {"skipped_finished", skipped},
                {"render_seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - t_loop).count()},
                {"first_frame_seconds", first_frame_s},
                {"frames", index_frames}};
    const std::string text = idx.dump(1) + "\n";
    return write_bytes_atomically((out / index_name).string(), text.data(), text.size());
  };

  // Frame k's PNGs and record are written on a second thread while frame k+1 is scanned (at most one write
  // in flight); the index lists a frame only once its record is on disk.
  struct PendingWrite {
    std::future<Status> done;
    json entry;
    uint64_t k = 0;
  };
  std::optional<PendingWrite> pending;
  Progress progress(mine.size());
  auto settle = [&]() -> Status {
    if (!pending) return ok_status();
    Status st = pending->done.get();
    PendingWrite w = std::move(*pending);
    pending.reset();
    if (!st) return st;
    ++rendered;
    index_frames.push_back(w.entry);
    progress.update(w.k + 1, rendered);
    if (rendered % 50 == 0) return write_index(false);
    return ok_status();
  };
  for (size_t k = 0; k < mine.size(); ++k) {
    const FrameSpec& f = *mine[k];
    const json spec = spec_json(f);
    const std::string stem = (frames_dir / f.id).string();
    const std::string record_path = stem + ".json";
    const json entry = {{"id", f.id}, {"index", f.index}, {"image", "frames/" + f.id + ".png"},
                        {"labels", "frames/" + f.id + "_labels.png"}, {"record", "frames/" + f.id + ".json"}};
    if (fs::exists(record_path, ec)) {
      if (!resume) {
        return report("batch", fail(ErrorCode::InvalidArgument, record_path, " exists: ", out.string(),
                                    " already holds frames of a run; add --resume to continue it or choose another --out"));
      }
      std::ifstream in(record_path);
      json old = json::parse(in, nullptr, false);
      if (old.is_discarded() || !old.contains("spec") || old["spec"] != spec) {
        return report("batch", fail(ErrorCode::InvalidArgument, record_path, ": --resume with another plan (the finished "
                                    "frame's spec differs from the plan's); use a new --out"));
      }
      if (Status st = settle(); !st) return report("batch", st.error());
      ++skipped;
      index_frames.push_back(entry);
      progress.update(k + 1, rendered);
      continue;
    }
    const auto t_pose = std::chrono::steady_clock::now();
    if (Status st = posing.apply(*session, f); !st) return report("batch", st.error());
    const auto t_snap = std::chrono::steady_clock::now();
    ProbePlacement at = f.at;
    if (f.snap) {
      auto s = session->snap_to_skin(at);
      if (!s) return report("batch", fail(s.error().code, "frame ", f.id, ": ", s.error().message));
      at = *s;
    }
    const auto t_scan = std::chrono::steady_clock::now();
    auto frame = session->scan(f.probe, at, {.read_envelope = false});
    const auto t_done = std::chrono::steady_clock::now();
    auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
    const json host_ms = {{"pose", ms(t_pose, t_snap)}, {"snap", ms(t_snap, t_scan)}, {"scan", ms(t_scan, t_done)}};
    if (first_frame_s < 0) first_frame_s = std::chrono::duration<double>(t_done - t_loop).count();
    if (!frame) return report("batch", fail(frame.error().code, "frame ", f.id, ": ", frame.error().message));
    json gpu_ms = json::object();
    for (const StageTime& s : frame->stages) gpu_ms[s.stage] = s.gpu_ms;
    json fan = {{"mm_per_px", frame->fan.mm_per_px}};
    if (f.probe.type == ProbeType::Linear) {
      fan["x_px"] = frame->fan.x_px;
      fan["y_px"] = frame->fan.y_px;
    } else {
      fan["apex_px"] = frame->fan.apex_px;
      fan["radius_px"] = frame->fan.radius_px;
      fan["angle_deg"] = frame->fan.angle_deg;
    }
    const json record = {
        {"spec", spec}, {"id", f.id}, {"body", a.positional[0]}, {"rig", rig_request->rig},
        {"pose", f.pose}, {"breath_phase", f.breath_phase}, {"seed", f.probe.seed}, {"probe", probe_json(f.probe)},
        {"probe_frame", {{"position_mm", v3(frame->frame.position_mm)}, {"beam", v3(frame->frame.beam)},
                         {"lateral", v3(frame->frame.lateral)}, {"elevation", v3(frame->frame.elevation)}}},
        {"mapping", session->scanner().mapping().name()}, {"fan", fan}, {"gpu_ms", gpu_ms}, {"host_ms", host_ms},
        {"files", {{"image", f.id + ".png"}, {"labels", f.id + "_labels.png"}}}};
    std::string text = record.dump(1) + "\n";
    if (Status st = settle(); !st) return report("batch", st.error());
    pending = PendingWrite{std::async(std::launch::async,
                                      [fr = std::move(*frame), stem, record_path, text = std::move(text)]() -> Status {
                                        if (Status st = write_frame(fr, {.image = stem + ".png", .labels = stem + "_labels.png"}); !st) {
                                          return st;
                                        }
                                        // The record goes last: a frame with a record is finished.
                                        return write_bytes_atomically(record_path, text.data(), text.size());
                                      }),
                           entry, k};
  }
  if (Status st = settle(); !st) return report("batch", st.error());
  if (Status st = write_index(true); !st) return report("batch", st.error());
  return 0;
}

}  // namespace sonovox::cli
