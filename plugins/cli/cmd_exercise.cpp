// sonovox exercise list [BODY] [--json]
//   The shipped exercises (assets/exercises, curriculum order); with BODY, each one's target resolved on
//   it (centre, plane normal, marker, acoustic window), or the reason it does not resolve.
// sonovox exercise score BODY --exercise ID|FILE.json --at X,Y,Z --beam X,Y,Z --lateral X,Y,Z
//                   [--snap-to-skin] [--json]
//   How well a placement shows the exercise's target plane: the score 0..100 and each component.
#include <iomanip>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "probe_options.h"
#include "sonovox/training/exercise.h"

namespace sonovox::cli {
namespace {

constexpr const char* kUsage =
    "usage: sonovox exercise list [BODY] [--json]\n"
    "       sonovox exercise score BODY --exercise ID|FILE.json --at X,Y,Z --beam X,Y,Z --lateral X,Y,Z "
    "[--snap-to-skin] [--json]";

nlohmann::json vec(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

nlohmann::json target_json(const ExerciseTarget& t) {
  nlohmann::json j = {{"centre_mm", vec(t.centre_mm)}, {"normal", vec(t.normal)},
                      {"window_centre_mm", vec(t.window_centre_mm)}, {"window_outward", vec(t.window_outward)},
                      {"required_labels", t.required_labels}};
  if (t.marker) j["marker"] = vec(*t.marker);
  return j;
}

nlohmann::json score_json(const ExerciseScore& s) {
  return {{"score", s.score},
          {"components", {{"plane_angle_deg", s.plane_angle_deg}, {"plane_distance_mm", s.plane_distance_mm},
                          {"centre_offset_mm", s.centre_offset_mm}, {"marker_angle_deg", s.marker_angle_deg},
                          {"angle_score", s.angle_score}, {"distance_score", s.distance_score},
                          {"offset_score", s.offset_score}, {"marker_score", s.marker_score}}}};
}

int list(const Args& a) {
  constexpr const char* cmd = "exercise list";
  if (a.positional.size() > 2) return report(cmd, fail(ErrorCode::InvalidArgument, kUsage));
  std::optional<LabelVolume> body;
  if (a.positional.size() == 2) {
    auto b = load_body_with_progress(a.positional[1]);
    if (!b) return report(cmd, b.error());
    body = std::move(*b);
  }
  nlohmann::json out = nlohmann::json::array();
  int unresolved = 0;
  for (const std::string& id : exercise_names()) {
    auto spec = load_exercise(id);
    if (!spec) return report(cmd, spec.error());
    nlohmann::json j = {{"id", spec->id}, {"name", spec->name}, {"probe", to_string(spec->probe.type)},
                        {"pass_score", spec->pass_score}};
    if (body) {
      auto t = resolve_exercise(*spec, *body);
      if (t) {
        j["target"] = target_json(*t);
      } else {
        j["error"] = t.error().message;
        ++unresolved;
      }
    }
    out.push_back(j);
  }
  if (a.has("--json")) {
    std::cout << nlohmann::json{{"exercises", out}}.dump(2) << "\n";
  } else {
    std::cout << std::fixed << std::setprecision(1);
    for (const auto& j : out) {
      std::cout << std::left << std::setw(20) << j["id"].get<std::string>() << j["name"].get<std::string>() << "\n";
      if (j.contains("target")) {
        const auto& c = j["target"]["centre_mm"];
        const auto& w = j["target"]["window_centre_mm"];
        std::cout << "                    target (" << c[0].get<double>() << ", " << c[1].get<double>() << ", "
                  << c[2].get<double>() << ") mm, window (" << w[0].get<double>() << ", " << w[1].get<double>()
                  << ", " << w[2].get<double>() << ") mm\n";
      } else if (j.contains("error")) {
        std::cout << "                    does not resolve: " << j["error"].get<std::string>() << "\n";
      }
    }
  }
  // Every shipped exercise must resolve on a body with AustinMan's labels: say so in the exit code.
  return unresolved == 0 ? 0 : 1;
}

int score(const Args& a) {
  constexpr const char* cmd = "exercise score";
  if (a.positional.size() != 2 || !a.value("--exercise")) return report(cmd, fail(ErrorCode::InvalidArgument, kUsage));
  auto spec = load_exercise(*a.value("--exercise"));
  if (!spec) return report(cmd, spec.error());
  auto at = placement_from_args(a);
  if (!at) return report(cmd, at.error());
  auto body = load_body_with_progress(a.positional[1]);
  if (!body) return report(cmd, body.error());
  auto target = resolve_exercise(*spec, *body);
  if (!target) return report(cmd, target.error());
  ProbePlacement placement = *at;
  if (a.has("--snap-to-skin")) {
    auto snapped = snap_to_skin(*body, placement);
    if (!snapped) return report(cmd, snapped.error());
    placement = *snapped;
  }
  const ExerciseScore s = score_geometry(*spec, *target, spec->probe, placement);
  const std::vector<ExerciseHint> hints = exercise_hints(*spec, *target, placement);
  if (a.has("--json")) {
    nlohmann::json j = score_json(s);
    static const char* kKinds[] = {"rotate", "tilt", "rock", "slide"};
    j["hints"] = nlohmann::json::array();
    for (const ExerciseHint& h : hints)
      j["hints"].push_back({{"kind", kKinds[int(h.kind)]}, {"axis", vec(h.axis)}, {"amount", h.amount}, {"text", h.text}});
    j["exercise"] = spec->id;
    j["placement"] = {{"position_mm", vec(placement.position_mm)}, {"beam", vec(placement.beam)},
                      {"lateral", vec(placement.lateral)}};
    j["target"] = target_json(*target);
    j["pass"] = s.score >= spec->pass_score;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << std::fixed << std::setprecision(1) << spec->id << ": score " << s.score << " (pass "
              << spec->pass_score << "): plane " << s.plane_angle_deg << " deg, " << s.plane_distance_mm
              << " mm off it, target " << s.centre_offset_mm << " mm from the image centre, marker "
              << s.marker_angle_deg << " deg\n";
    for (const ExerciseHint& h : hints) std::cout << "  hint: " << h.text << "\n";
  }
  return 0;
}

}  // namespace

int cmd_exercise(int argc, char** argv) {
  auto args = parse_args(argc, argv, 2, {"--json", "--snap-to-skin"}, {"--exercise", "--at", "--beam", "--lateral"});
  if (!args) return report("exercise", args.error());
  if (args->positional.empty()) return report("exercise", fail(ErrorCode::InvalidArgument, kUsage));
  const std::string& sub = args->positional[0];
  if (sub == "list") return list(*args);
  if (sub == "score") return score(*args);
  return report("exercise", fail(ErrorCode::InvalidArgument, "unknown subcommand '", sub, "'\n", kUsage));
}

}  // namespace sonovox::cli
