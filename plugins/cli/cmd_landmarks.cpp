// sonovox landmarks BODY [--tissue NAME|GRAY]... [--interface A:B]... [--max-gap-mm G] [--min-voxels N] [--json]
// The landmarks exercises are built from, computed from the labels: each tissue's connected pieces
// (centroid, principal axes, spreads, volume) and the interfaces between tissues.
#include <iomanip>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "sonovox/training/landmarks.h"

namespace sonovox::cli {
namespace {

// The organs of the shipped curriculum's views, and the recesses between them.
const char* const kDefaultTissues[] = {"Liver", "Kidney", "Spleen", "GallBladder", "Bladder", "Aorta", "HeartMuscle"};
const char* const kDefaultInterfaces[] = {"Liver:Kidney", "Spleen:Kidney"};

Result<uint8_t> tissue_label(const LabelVolume& body, const std::string& option, const std::string& text) {
  if (const TissueProperties* t = body.tissues().find(std::string_view(text))) return t->gray;
  char* end = nullptr;
  const long g = std::strtol(text.c_str(), &end, 10);
  if (!text.empty() && *end == '\0' && g >= 1 && g <= 255) return uint8_t(g);
  return fail(ErrorCode::InvalidArgument, option, " '", text, "': not a tissue name of the body's table nor a label 1..255");
}

nlohmann::json vec(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

nlohmann::json shape_json(const LabelVolume& body, const TissueShape& s) {
  const TissueProperties* t = body.tissues().find(s.label);
  return {{"label", s.label}, {"name", t ? t->name : "?"}, {"voxels", s.voxels}, {"volume_ml", s.volume_ml},
          {"centroid_mm", vec(s.centroid_mm)}, {"axes", {vec(s.axes[0]), vec(s.axes[1]), vec(s.axes[2])}},
          {"sigma_mm", vec(s.sigma_mm)}};
}

}  // namespace

int cmd_landmarks(int argc, char** argv) {
  constexpr const char* cmd = "landmarks";
  auto args = parse_args(argc, argv, 2, {"--json"}, {"--tissue", "--interface", "--min-voxels", "--max-gap-mm"});
  if (!args) return report(cmd, args.error());
  if (args->positional.size() != 1) {
    return report(cmd, fail(ErrorCode::InvalidArgument, "usage: sonovox landmarks BODY [--tissue NAME|GRAY]... "
                                                        "[--interface A:B]... [--max-gap-mm G] [--min-voxels N] [--json]"));
  }
  LandmarkOptions options;
  options.min_voxels = 20;
  if (const std::string* v = args->value("--min-voxels")) {
    auto n = parse_number("--min-voxels", *v);
    if (!n) return report(cmd, n.error());
    if (!(*n >= 1)) return report(cmd, fail(ErrorCode::InvalidArgument, "--min-voxels ", *v, ": must be >= 1"));
    options.min_voxels = uint64_t(*n);
  }
  double max_gap_mm = 20.0;
  if (const std::string* v = args->value("--max-gap-mm")) {
    auto g = parse_number("--max-gap-mm", *v);
    if (!g) return report(cmd, g.error());
    max_gap_mm = *g;
  }
  auto body = load_body_with_progress(args->positional[0]);
  if (!body) return report(cmd, body.error());

  std::vector<std::string> tissues, interfaces;
  for (const auto& [k, v] : args->options) {
    if (k == "--tissue") tissues.push_back(v);
    if (k == "--interface") interfaces.push_back(v);
  }
  const bool defaults = tissues.empty() && interfaces.empty();
  if (defaults) {
    tissues.assign(std::begin(kDefaultTissues), std::end(kDefaultTissues));
    interfaces.assign(std::begin(kDefaultInterfaces), std::end(kDefaultInterfaces));
  }
  nlohmann::json out = {{"body", args->positional[0]}, {"voxel_mm", body->voxel_mm()}};
  out["tissues"] = nlohmann::json::array();
  out["interfaces"] = nlohmann::json::array();
  for (const std::string& name : tissues) {
    auto label = tissue_label(*body, "--tissue", name);
    if (!label) return report(cmd, label.error());
    auto pieces = tissue_components(*body, *label, options);
    if (!pieces && defaults && pieces.error().code == ErrorCode::NotFound) continue;  // a body without it
    if (!pieces) return report(cmd, pieces.error());
    nlohmann::json j = {{"tissue", name}, {"label", *label}, {"components", nlohmann::json::array()}};
    for (const TissueShape& s : *pieces) j["components"].push_back(shape_json(*body, s));
    out["tissues"].push_back(j);
  }
  for (const std::string& pair : interfaces) {
    const size_t colon = pair.find(':');
    if (colon == std::string::npos) {
      return report(cmd, fail(ErrorCode::InvalidArgument, "--interface '", pair, "': expected A:B (two tissues)"));
    }
    auto a = tissue_label(*body, "--interface", pair.substr(0, colon));
    auto b = tissue_label(*body, "--interface", pair.substr(colon + 1));
    if (!a) return report(cmd, a.error());
    if (!b) return report(cmd, b.error());
    auto f = tissue_interface(*body, *a, *b, max_gap_mm, options);
    if (!f && defaults && f.error().code == ErrorCode::NotFound) continue;
    if (!f) return report(cmd, f.error());
    out["interfaces"].push_back({{"interface", pair}, {"a", *a}, {"b", *b}, {"faces", f->faces},
                                 {"area_mm2", f->area_mm2}, {"mean_gap_mm", f->mean_gap_mm},
                                 {"centroid_mm", vec(f->centroid_mm)},
                                 {"normal", vec(f->normal)}});
  }
  if (args->has("--json")) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::cout << std::fixed << std::setprecision(1);
  for (const auto& t : out["tissues"]) {
    for (const auto& c : t["components"]) {
      const auto& p = c["centroid_mm"];
      std::cout << std::left << std::setw(12) << c["name"].get<std::string>() << std::right << std::setw(9)
                << c["volume_ml"].get<double>() << " ml  centroid (" << p[0].get<double>() << ", "
                << p[1].get<double>() << ", " << p[2].get<double>() << ") mm  long axis ("
                << std::setprecision(2) << c["axes"][0][0].get<double>() << ", " << c["axes"][0][1].get<double>()
                << ", " << c["axes"][0][2].get<double>() << ")\n"
                << std::setprecision(1);
    }
  }
  for (const auto& f : out["interfaces"]) {
    const auto& p = f["centroid_mm"];
    std::cout << std::left << std::setw(22) << f["interface"].get<std::string>() << std::right
              << f["area_mm2"].get<double>() << " mm2  centroid (" << p[0].get<double>() << ", "
              << p[1].get<double>() << ", " << p[2].get<double>() << ") mm\n";
  }
  return 0;
}

}  // namespace sonovox::cli
