// sonovox scan BODY [--rig R --pose P --breath B --mapping M] --probe convex|linear|phased
//               --at X,Y,Z --beam X,Y,Z --lateral X,Y,Z [--snap-to-skin] [--depth-mm D --frequency-mhz F
//               --gain-db G --tgc v1,...,v8 --dynamic-range-db R --focal-depth-mm Z --lines N --samples M
//               --seed S --image W,H] --out us.png [--labels labels.png] [--mask mask.png] [--envelope env.f32]
//               [--json]
// Outputs are written all or nothing (write_frame).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "probe_options.h"
#include "sonovox/gpu/gpu.h"
#include "sonovox/ultrasound/frame_io.h"
#include "sonovox/ultrasound/scanner.h"
#include "sonovox/volume/body.h"
#include "rig_options.h"

namespace sonovox::cli {
namespace {

constexpr const char* kUsage =
    "usage: sonovox scan BODY [--rig RIG --pose POSE --breath PHASE --breath-model organ|bone|none "
    "--mapping sphere|hull|inverse] --probe convex|linear|phased --at X,Y,Z --beam X,Y,Z --lateral X,Y,Z "
    "[--snap-to-skin] [--depth-mm D --frequency-mhz F --bandwidth B --aperture-mm A --slice-thickness-mm T --gain-db G --tgc v1,...,v8 --dynamic-range-db R "
    "--focal-depth-mm Z --lines N --samples M --seed S --image W,H] --out us.png [--labels labels.png] "
    "[--envelope env.f32] [--json]";

nlohmann::json frame_json(const ProbeDesc& p, const UltrasoundFrame& f, const std::string& mapping) {
  nlohmann::json j;
  auto v3 = [](const glm::dvec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); };
  j["probe"] = to_string(p.type);
  j["parameters"] = {{"depth_mm", p.depth_mm},
                     {"frequency_mhz", p.frequency_mhz},
                     {"bandwidth", p.bandwidth},
                     {"gain_db", p.gain_db},
                     {"tgc_db", p.tgc_db},
                     {"dynamic_range_db", p.dynamic_range_db},
                     {"focal_depth_mm", p.focal_depth_mm},
                     {"lines", p.lines},
                     {"samples", p.samples},
                     {"slice_thickness_mm", p.slice_thickness_mm},
                     {"elevation_samples", p.elevation_samples},
                     {"seed", p.seed},
                     {"aperture_mm", p.aperture_mm},
                     {"image_size", {p.image_width, p.image_height}}};
  if (p.type == ProbeType::Convex) j["parameters"]["radius_mm"] = p.radius_mm;
  if (p.type == ProbeType::Linear) j["parameters"]["width_mm"] = p.width_mm;
  else j["parameters"]["field_of_view_deg"] = p.field_of_view_deg;
  j["placement"] = {{"position_mm", v3(f.frame.position_mm)}, {"beam", v3(f.frame.beam)},
                    {"lateral", v3(f.frame.lateral)}, {"elevation", v3(f.frame.elevation)}};
  j["mapping"] = mapping;
  nlohmann::json fan = {{"mm_per_px", f.fan.mm_per_px}};
  if (p.type == ProbeType::Linear) {
    fan["x_px"] = f.fan.x_px;
    fan["y_px"] = f.fan.y_px;
  } else {
    fan["apex_px"] = f.fan.apex_px;
    fan["radius_px"] = f.fan.radius_px;
    fan["angle_deg"] = f.fan.angle_deg;
  }
  j["fan"] = fan;
  j["envelope"] = {{"shape", {f.lines, f.samples}}, {"dtype", "float32"}, {"order", "row-major, lines x samples"}};
  nlohmann::json stages = nlohmann::json::object();
  for (const StageTime& s : f.stages) stages[s.stage] = s.gpu_ms;
  j["gpu_ms"] = stages;
  j["gpu_ms_total"] = f.total_gpu_ms();
  return j;
}

}  // namespace

int cmd_scan(int argc, char** argv) {
  auto args = parse_args(argc, argv, 2, {"--snap-to-skin", "--json"},
                         {"--rig", "--pose", "--breath", "--breath-model", "--mapping", "--probe", "--at", "--beam", "--lateral",
                          "--depth-mm", "--frequency-mhz", "--bandwidth", "--aperture-mm", "--slice-thickness-mm",
                          "--gain-db", "--tgc", "--dynamic-range-db",
                          "--focal-depth-mm", "--lines", "--samples", "--seed", "--image", "--out", "--labels",
                          "--mask", "--envelope"});
  if (!args) return report("scan", args.error());
  const Args& a = *args;
  if (a.positional.size() != 1 || !a.value("--out") || !a.value("--at") || !a.value("--beam") || !a.value("--lateral")) {
    return report("scan", fail(ErrorCode::InvalidArgument, kUsage));
  }
  auto rig_request = parse_rig_options(a, a.positional[0]);
  if (!rig_request) return report("scan", rig_request.error());
  auto type = parse_probe_type(a.value("--probe") ? *a.value("--probe") : "convex");
  if (!type) return report("scan", type.error());
  ProbeDesc probe = probe_preset(*type);
  if (Status st = apply_probe_options(a, probe); !st) return report("scan", st.error());
  ProbePlacement at;
  struct Vec { const char* name; glm::dvec3* dst; };
  for (const Vec& o : {Vec{"--at", &at.position_mm}, Vec{"--beam", &at.beam}, Vec{"--lateral", &at.lateral}}) {
    auto v = parse_vec3(o.name, *a.value(o.name));
    if (!v) return report("scan", v.error());
    *o.dst = *v;
  }
  if (Status st = validate(at); !st) return report("scan", st.error());

  auto body = load_body_with_progress(a.positional[0]);
  if (!body) return report("scan", body.error());
  auto ctx = gpu::Context::create();
  if (!ctx) return report("scan", ctx.error());
  // A posed, breathing body: every sample point goes back to the rest pose on the GPU (ScanSession).
  auto session = make_scan_session(*ctx, *body, *rig_request);
  if (!session) return report("scan", session.error());
  if (a.has("--snap-to-skin")) {
    auto snapped = session->snap_to_skin(at);
    if (!snapped) return report("scan", snapped.error());
    at = *snapped;
  }
  auto frame = session->scan(probe, at, {.read_envelope = a.value("--envelope") != nullptr});
  if (!frame) return report("scan", frame.error());
  FrameOutputPaths paths{.image = *a.value("--out")};
  if (const std::string* p = a.value("--labels")) paths.labels = *p;
  if (const std::string* p = a.value("--envelope")) paths.envelope = *p;
  if (const std::string* p = a.value("--mask")) paths.mask = *p;
  if (Status st = write_frame(*frame, paths); !st) return report("scan", st.error());
  if (a.has("--json")) {
    nlohmann::json j = frame_json(probe, *frame, session->scanner().mapping().name());
    j["body"] = a.positional[0];
    j["device"] = ctx->info().name;
    j["outputs"] = {{"image", *a.value("--out")}};
    if (const std::string* p = a.value("--labels")) j["outputs"]["labels"] = *p;
    if (const std::string* p = a.value("--envelope")) j["outputs"]["envelope"] = *p;
    if (const std::string* p = a.value("--mask")) j["outputs"]["mask"] = *p;
    std::cout << j.dump(2) << "\n";
  }
  return 0;
}

}  // namespace sonovox::cli
