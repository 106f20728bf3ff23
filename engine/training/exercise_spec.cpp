// Exercise files (sonovox/training/exercise.h; format in assets/exercises/README.md): JSON to ExerciseSpec,
// every error naming the file and the field; the shipped curriculum, embedded.
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sonovox/embedded/exercise_assets.h"
#include "sonovox/training/exercise.h"

namespace sonovox {
namespace {

using json = nlohmann::json;

// Parsing context: the file and the path to the current field, for errors.
struct Ctx {
  const std::string& where;
  template <class... A>
  Error error(const std::string& field, const A&... a) const {
    return fail(ErrorCode::InvalidArgument, where, ": ", field, ": ", a...);
  }
};

Status only_keys(const Ctx& c, const json& j, const std::string& field, std::initializer_list<const char*> keys) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) {
      std::string list;
      for (const char* k : keys) list += std::string(list.empty() ? "" : ", ") + k;
      return c.error(field, "unknown key '", it.key(), "' (expected one of: ", list, ")");
    }
  }
  return ok_status();
}

Result<double> number(const Ctx& c, const json& j, const std::string& field, double lo, double hi) {
  if (!j.is_number()) return c.error(field, "expected a number, got ", j.dump());
  const double v = j.get<double>();
  if (!std::isfinite(v) || v < lo || v > hi) return c.error(field, "must be within [", lo, ", ", hi, "], got ", v);
  return v;
}

// An optional number: `dst` keeps its default when `key` is absent.
Status optional_number(const Ctx& c, const json& j, const char* key, const std::string& field, double lo, double hi,
                       double& dst) {
  if (!j.contains(key)) return ok_status();
  auto v = number(c, j[key], field, lo, hi);
  if (!v) return v.error();
  dst = *v;
  return ok_status();
}

Result<std::string> text(const Ctx& c, const json& j, const std::string& field) {
  if (!j.is_string() || j.get<std::string>().empty()) return c.error(field, "expected a non-empty string, got ", j.dump());
  return j.get<std::string>();
}

Result<glm::dvec3> vec3(const Ctx& c, const json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 3) return c.error(field, "expected [x, y, z], got ", j.dump());
  glm::dvec3 v{0.0};
  for (int k = 0; k < 3; ++k) {
    auto x = number(c, j[size_t(k)], field + "[" + std::to_string(k) + "]", -1e4, 1e4);
    if (!x) return x.error();
    v[k] = *x;
  }
  return v;
}

// "A:B" -> (A, B).
Status pair(const Ctx& c, const json& j, const std::string& field, std::string& a, std::string& b) {
  auto s = text(c, j, field);
  if (!s) return s.error();
  const size_t colon = s->find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == s->size() || s->find(':', colon + 1) != std::string::npos) {
    return c.error(field, "expected \"TissueA:TissueB\", got '", *s, "'");
  }
  a = s->substr(0, colon);
  b = s->substr(colon + 1);
  return ok_status();
}

// PIECE: "Liver" | {"tissue": "Kidney", "piece": "all"|"largest"|"left"|"right"|N}
Result<PieceRef> piece(const Ctx& c, const json& j, const std::string& field) {
  PieceRef p;
  if (j.is_string()) {
    p.tissue = j.get<std::string>();
    if (p.tissue.empty()) return c.error(field, "empty tissue name");
    return p;
  }
  if (!j.is_object()) return c.error(field, "expected a tissue name or {\"tissue\": ..., \"piece\": ...}, got ", j.dump());
  SVX_TRY(only_keys(c, j, field, {"tissue", "piece"}));
  if (!j.contains("tissue")) return c.error(field, "missing \"tissue\"");
  auto t = text(c, j["tissue"], field + ".tissue");
  if (!t) return t.error();
  p.tissue = *t;
  if (j.contains("piece")) {
    const json& w = j["piece"];
    if (w.is_number_integer() && w.get<int>() >= 0 && w.get<int>() < 64) {
      p.which = PieceRef::Which::Index;
      p.index = w.get<int>();
    } else if (w == "all") {
      p.which = PieceRef::Which::All;
    } else if (w == "largest") {
      p.which = PieceRef::Which::Largest;
    } else if (w == "left") {
      p.which = PieceRef::Which::Left;
    } else if (w == "right") {
      p.which = PieceRef::Which::Right;
    } else {
      return c.error(field + ".piece", "expected \"all\", \"largest\", \"left\", \"right\" or an index 0..63, got ", w.dump());
    }
  }
  return p;
}

Result<PointRef> point(const Ctx& c, const json& j, const std::string& field) {
  if (!j.is_object()) return c.error(field, "expected a point ({\"centroid\": ...}, {\"interface\": \"A:B\"} or {\"between\": [...]}), got ", j.dump());
  SVX_TRY(only_keys(c, j, field, {"centroid", "level_of", "level_half_mm", "interface", "max_gap_mm", "between", "t",
                                  "offset_mm"}));
  const int kinds = int(j.contains("centroid")) + int(j.contains("interface")) + int(j.contains("between"));
  if (kinds != 1) return c.error(field, "needs exactly one of \"centroid\", \"interface\", \"between\"");
  if ((j.contains("level_of") || j.contains("level_half_mm")) && !j.contains("centroid")) {
    return c.error(field, "\"level_of\" goes with \"centroid\"");
  }
  PointRef p;
  if (j.contains("centroid")) {
    auto pc = piece(c, j["centroid"], field + ".centroid");
    if (!pc) return pc.error();
    p.piece = *pc;
    if (j.contains("level_of")) {
      auto q = point(c, j["level_of"], field + ".level_of");
      if (!q) return q.error();
      p.level_of.push_back(*q);
    }
    SVX_TRY(optional_number(c, j, "level_half_mm", field + ".level_half_mm", 0.5, 200.0, p.level_half_mm));
  } else if (j.contains("interface")) {
    p.kind = PointRef::Kind::Interface;
    SVX_TRY(pair(c, j["interface"], field + ".interface", p.a, p.b));
  } else {
    p.kind = PointRef::Kind::Between;
    const json& list = j["between"];
    if (!list.is_array() || list.size() != 2) return c.error(field + ".between", "expected two points");
    for (size_t k = 0; k < 2; ++k) {
      auto q = point(c, list[k], field + ".between[" + std::to_string(k) + "]");
      if (!q) return q.error();
      p.between.push_back(*q);
    }
  }
  SVX_TRY(optional_number(c, j, "max_gap_mm", field + ".max_gap_mm", 0.0, 200.0, p.max_gap_mm));
  SVX_TRY(optional_number(c, j, "t", field + ".t", -1.0, 2.0, p.t));
  if (j.contains("offset_mm")) {
    auto o = vec3(c, j["offset_mm"], field + ".offset_mm");
    if (!o) return o.error();
    p.offset_mm = *o;
  }
  return p;
}

Result<glm::dvec3> body_axis(const Ctx& c, const std::string& s, const std::string& field) {
  struct A { const char* name; glm::dvec3 v; };
  static const A axes[] = {{"anterior", {1, 0, 0}}, {"posterior", {-1, 0, 0}}, {"left", {0, 1, 0}},
                           {"right", {0, -1, 0}},   {"superior", {0, 0, 1}},   {"inferior", {0, 0, -1}}};
  for (const A& a : axes)
    if (s == a.name) return a.v;
  return c.error(field, "unknown body axis '", s, "' (anterior, posterior, left, right, superior, inferior)");
}

Result<DirectionRef> direction(const Ctx& c, const json& j, const std::string& field) {
  DirectionRef d;
  if (j.is_string()) {
    auto v = body_axis(c, j.get<std::string>(), field);
    if (!v) return v.error();
    d.body = *v;
    return d;
  }
  if (!j.is_object()) return c.error(field, "expected a body axis name or a direction object, got ", j.dump());
  SVX_TRY(only_keys(c, j, field, {"body", "axis", "index", "normal", "max_gap_mm", "from", "to", "negate"}));
  const int kinds = int(j.contains("body")) + int(j.contains("axis")) + int(j.contains("normal")) + int(j.contains("from"));
  if (kinds != 1) return c.error(field, "needs exactly one of \"body\", \"axis\", \"normal\", \"from\"/\"to\"");
  if (j.contains("body")) {
    auto s = text(c, j["body"], field + ".body");
    if (!s) return s.error();
    auto v = body_axis(c, *s, field + ".body");
    if (!v) return v.error();
    d.body = *v;
  } else if (j.contains("axis")) {
    d.kind = DirectionRef::Kind::Axis;
    auto p = piece(c, j["axis"], field + ".axis");
    if (!p) return p.error();
    d.piece = *p;
    if (j.contains("index")) {
      if (!j["index"].is_number_integer() || j["index"].get<int>() < 0 || j["index"].get<int>() > 2) {
        return c.error(field + ".index", "expected 0, 1 or 2 (the longest principal axis first), got ", j["index"].dump());
      }
      d.axis = j["index"].get<int>();
    }
  } else if (j.contains("normal")) {
    d.kind = DirectionRef::Kind::Normal;
    SVX_TRY(pair(c, j["normal"], field + ".normal", d.a, d.b));
  } else {
    d.kind = DirectionRef::Kind::FromTo;
    if (!j.contains("to")) return c.error(field, "\"from\" needs \"to\"");
    for (const char* k : {"from", "to"}) {
      auto q = point(c, j[k], field + "." + k);
      if (!q) return q.error();
      d.from_to.push_back(*q);
    }
  }
  SVX_TRY(optional_number(c, j, "max_gap_mm", field + ".max_gap_mm", 0.0, 200.0, d.max_gap_mm));
  if (j.contains("negate")) {
    if (!j["negate"].is_boolean()) return c.error(field + ".negate", "expected true or false");
    d.negate = j["negate"].get<bool>();
  }
  return d;
}

Status probe(const Ctx& c, const json& j, ProbeDesc& p) {
  if (!j.is_object()) return c.error("probe", "expected an object");
  if (!j.contains("type")) return c.error("probe", "missing \"type\" (convex, linear or phased)");
  auto t = text(c, j["type"], "probe.type");
  if (!t) return t.error();
  auto type = parse_probe_type(*t);
  if (!type) return c.error("probe.type", type.error().message);
  p = probe_preset(*type);
  struct F { const char* key; double* dst; };
  const F fields[] = {{"depth_mm", &p.depth_mm},         {"frequency_mhz", &p.frequency_mhz},
                      {"bandwidth", &p.bandwidth},       {"focal_depth_mm", &p.focal_depth_mm},
                      {"gain_db", &p.gain_db},           {"dynamic_range_db", &p.dynamic_range_db},
                      {"aperture_mm", &p.aperture_mm},   {"slice_thickness_mm", &p.slice_thickness_mm},
                      {"field_of_view_deg", &p.field_of_view_deg}};
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() == "type") continue;
    bool known = false;
    for (const F& f : fields) {
      if (it.key() != f.key) continue;
      auto v = number(c, it.value(), std::string("probe.") + f.key, -1e6, 1e6);
      if (!v) return v.error();
      *f.dst = *v;
      known = true;
    }
    if (!known) return c.error("probe", "unknown key '", it.key(), "'");
  }
  if (Status st = validate(p); !st) return c.error("probe", st.error().message);
  return ok_status();
}

}  // namespace

Result<ExerciseSpec> parse_exercise(std::string_view json_text, const std::string& where) {
  const Ctx c{where};
  json j = json::parse(json_text.begin(), json_text.end(), nullptr, false);
  if (j.is_discarded()) {
    // Parse again with exceptions for the position of the error.
    try {
      j = json::parse(json_text.begin(), json_text.end());
    } catch (const json::parse_error& e) {
      return fail(ErrorCode::InvalidArgument, where, ": not valid JSON: ", e.what());
    }
  }
  if (!j.is_object()) return c.error("(top level)", "expected an object");
  SVX_TRY(only_keys(c, j, "(top level)", {"id", "name", "teaching", "probe", "window", "target", "required",
                                          "tolerances", "pass_score", "hold_seconds"}));
  for (const char* k : {"id", "name", "probe", "window", "target", "required"})
    if (!j.contains(k)) return c.error(k, "missing");
  ExerciseSpec s;
  for (auto [key, dst] : {std::pair{"id", &s.id}, std::pair{"name", &s.name}}) {
    auto v = text(c, j[key], key);
    if (!v) return v.error();
    *dst = *v;
  }
  if (j.contains("teaching")) {
    auto v = text(c, j["teaching"], "teaching");
    if (!v) return v.error();
    s.teaching = *v;
  }
  SVX_TRY(probe(c, j["probe"], s.probe));

  const json& w = j["window"];
  if (!w.is_object()) return c.error("window", "expected an object");
  SVX_TRY(only_keys(c, w, "window", {"from", "toward", "radius_mm"}));
  if (!w.contains("from") || !w.contains("toward")) return c.error("window", "needs \"from\" (a point) and \"toward\" (a direction)");
  auto from = point(c, w["from"], "window.from");
  if (!from) return from.error();
  s.window_from = *from;
  auto toward = direction(c, w["toward"], "window.toward");
  if (!toward) return toward.error();
  s.window_toward = *toward;
  SVX_TRY(optional_number(c, w, "radius_mm", "window.radius_mm", 1.0, 500.0, s.window_radius_mm));

  const json& t = j["target"];
  if (!t.is_object()) return c.error("target", "expected an object");
  SVX_TRY(only_keys(c, t, "target", {"centre", "normal", "in_plane", "marker"}));
  if (!t.contains("centre")) return c.error("target", "missing \"centre\"");
  auto centre = point(c, t["centre"], "target.centre");
  if (!centre) return centre.error();
  s.centre = *centre;
  if (t.contains("normal") == t.contains("in_plane")) {
    return c.error("target", "needs exactly one of \"normal\" (a direction) and \"in_plane\" (two directions)");
  }
  if (t.contains("normal")) {
    auto n = direction(c, t["normal"], "target.normal");
    if (!n) return n.error();
    s.normal = *n;
  } else {
    const json& list = t["in_plane"];
    if (!list.is_array() || list.size() != 2) return c.error("target.in_plane", "expected two directions");
    for (size_t k = 0; k < 2; ++k) {
      auto d = direction(c, list[k], "target.in_plane[" + std::to_string(k) + "]");
      if (!d) return d.error();
      s.in_plane.push_back(*d);
    }
  }
  if (t.contains("marker")) {
    auto m = direction(c, t["marker"], "target.marker");
    if (!m) return m.error();
    s.marker = *m;
  }

  const json& req = j["required"];
  if (!req.is_array() || req.empty()) return c.error("required", "expected a non-empty list of structures");
  for (size_t k = 0; k < req.size(); ++k) {
    const std::string field = "required[" + std::to_string(k) + "]";
    RequiredStructure r;
    const json& e = req[k];
    if (e.is_object() && e.contains("min_visible")) {
      auto v = number(c, e["min_visible"], field + ".min_visible", 0.0, 1.0);
      if (!v) return v.error();
      r.min_visible = *v;
      json rest = e;
      rest.erase("min_visible");
      auto p = piece(c, rest, field);
      if (!p) return p.error();
      r.piece = *p;
    } else {
      auto p = piece(c, e, field);
      if (!p) return p.error();
      r.piece = *p;
    }
    s.required.push_back(r);
  }
  if (j.contains("tolerances")) {
    const json& tol = j["tolerances"];
    if (!tol.is_object()) return c.error("tolerances", "expected an object");
    SVX_TRY(only_keys(c, tol, "tolerances", {"angle_deg", "distance_mm"}));
    SVX_TRY(optional_number(c, tol, "angle_deg", "tolerances.angle_deg", 0.5, 90.0, s.tolerance_angle_deg));
    SVX_TRY(optional_number(c, tol, "distance_mm", "tolerances.distance_mm", 0.5, 200.0, s.tolerance_distance_mm));
  }
  SVX_TRY(optional_number(c, j, "pass_score", "pass_score", 1.0, 100.0, s.pass_score));
  SVX_TRY(optional_number(c, j, "hold_seconds", "hold_seconds", 0.0, 60.0, s.hold_seconds));
  return s;
}

std::vector<std::string> exercise_names() {
  std::vector<std::string> names;
  for (const auto& e : embedded::kExercises) names.emplace_back(e.name);
  return names;
}

Result<ExerciseSpec> load_exercise(const std::string& id_or_path) {
  for (const auto& e : embedded::kExercises)
    if (e.name == id_or_path) return parse_exercise(e.text, "assets/exercises/" + std::string(e.name) + ".json");
  if (id_or_path.size() < 5 || id_or_path.substr(id_or_path.size() - 5) != ".json") {
    std::string list;
    for (const std::string& n : exercise_names()) list += (list.empty() ? "" : ", ") + n;
    return fail(ErrorCode::NotFound, "no exercise '", id_or_path, "' (shipped: ", list, "; or a path to a .json file)");
  }
  std::ifstream in(id_or_path, std::ios::binary);
  if (!in) return fail(ErrorCode::NotFound, "cannot open exercise file '", id_or_path, "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_exercise(ss.str(), id_or_path);
}

}  // namespace sonovox
