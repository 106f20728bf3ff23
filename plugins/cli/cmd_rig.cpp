// sonovox rig make-phantom --out RIG.gltf|.glb     the built-in phantom's rig, from the phantom's joints
// sonovox rig make --joints JOINTS.json --out RIG.gltf  the humanoid rig at given joint positions
//     JOINTS.json: {"name": "...", "source": "...", "joints": {"pelvis": [x, y, z], ...} (mm, body frame),
//                   "breathing": {"diaphragm_z_mm": ..., ...} (optional, BreathingDesc fields)}
//     (scripts/make_austinman_rig.py writes one)
// sonovox rig info RIG.gltf|.glb|phantom [--json]    joints, hierarchy, limits, skin mesh, breathing
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "sonovox/rig/deformation.h"
#include "sonovox/rig/gltf_io.h"
#include "sonovox/rig/posed_body.h"
#include "sonovox/rig/skeleton.h"

namespace sonovox::cli {

namespace {

constexpr const char* kUsage =
    "usage: sonovox rig make-phantom --out RIG.gltf|.glb\n"
    "       sonovox rig make --joints JOINTS.json --out RIG.gltf|.glb\n"
    "       sonovox rig info RIG.gltf|.glb|phantom [--json]";

int make_phantom(int argc, char** argv) {
  auto args = parse_args(argc, argv, 3, {}, {"--out"});
  if (!args) return report("rig make-phantom", args.error());
  const std::string* out = args->value("--out");
  if (!out || !args->positional.empty()) {
    return report("rig make-phantom", fail(ErrorCode::InvalidArgument, "--out RIG.gltf is required; ", kUsage));
  }
  auto rig = make_phantom_rig();
  if (!rig) return report("rig make-phantom", rig.error());
  if (Status st = save_rig(*rig, *out); !st) return report("rig make-phantom", st.error());
  std::cout << "wrote " << *out << ": " << rig->skeleton.joints.size() << " joints\n";
  return 0;
}

Result<Rig> rig_from_joints_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) return fail(ErrorCode::NotFound, path, ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::exception& e) {
    return fail(ErrorCode::InvalidArgument, path, ": not valid JSON: ", e.what());
  }
  if (!j.is_object() || !j.contains("joints") || !j["joints"].is_object()) {
    return fail(ErrorCode::InvalidArgument, path, ": expected an object with \"joints\": {name: [x, y, z]}");
  }
  std::vector<std::pair<std::string, glm::dvec3>> pos;
  for (auto it = j["joints"].begin(); it != j["joints"].end(); ++it) {
    const auto& v = it.value();
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
      return fail(ErrorCode::InvalidArgument, path, ": joints.", it.key(), ": expected [x, y, z] in mm");
    }
    pos.emplace_back(it.key(), glm::dvec3(v[0].get<double>(), v[1].get<double>(), v[2].get<double>()));
  }
  auto rig = make_humanoid_rig(pos, j.value("name", std::string("rig")), j.value("source", path));
  if (!rig) return rig;
  if (j.contains("breathing")) {
    BreathingDesc& b = rig->breathing;
    const std::pair<const char*, double*> fields[] = {
        {"diaphragm_z_mm", &b.diaphragm_z_mm}, {"pelvis_z_mm", &b.pelvis_z_mm}, {"top_z_mm", &b.top_z_mm},
        {"trunk_center_x_mm", &b.trunk_center_x_mm}, {"trunk_center_y_mm", &b.trunk_center_y_mm},
        {"trunk_half_depth_mm", &b.trunk_half_depth_mm}, {"trunk_half_width_mm", &b.trunk_half_width_mm},
        {"organ_shift_mm", &b.organ_shift_mm}, {"chest_expansion_mm", &b.chest_expansion_mm}, {"chest_scale", &b.chest_scale}};
    for (auto it = j["breathing"].begin(); it != j["breathing"].end(); ++it) {
      bool known = false;
      for (const auto& [key, dst] : fields) {
        if (it.key() == key && it.value().is_number()) *dst = it.value().get<double>(), known = true;
      }
      if (!known) return fail(ErrorCode::InvalidArgument, path, ": breathing.", it.key(), " is not a known number field");
    }
    SVX_TRY(make_breath_field(*rig, 1.0));
  }
  return rig;
}

int make(int argc, char** argv) {
  auto args = parse_args(argc, argv, 3, {}, {"--joints", "--out"});
  if (!args) return report("rig make", args.error());
  const std::string* joints = args->value("--joints");
  const std::string* out = args->value("--out");
  if (!joints || !out || !args->positional.empty()) {
    return report("rig make", fail(ErrorCode::InvalidArgument, "--joints JOINTS.json and --out RIG.gltf are required; ", kUsage));
  }
  auto rig = rig_from_joints_json(*joints);
  if (!rig) return report("rig make", rig.error());
  if (Status st = save_rig(*rig, *out); !st) return report("rig make", st.error());
  std::cout << "wrote " << *out << ": " << rig->skeleton.joints.size() << " joints\n";
  return 0;
}

nlohmann::json vec(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

int info(int argc, char** argv) {
  auto args = parse_args(argc, argv, 3, {"--json"});
  if (!args) return report("rig info", args.error());
  if (args->positional.size() != 1) return report("rig info", fail(ErrorCode::InvalidArgument, "expected one RIG; ", kUsage));
  const std::string& path = args->positional[0];
  auto rig = path == "phantom" ? make_phantom_rig() : load_rig_spec(path);  // a file or a built-in name
  if (!rig) return report("rig info", rig.error());
  const Skeleton& sk = rig->skeleton;
  const auto world = sk.rest_world();
  auto field = make_breath_field(*rig, 1.0);
  nlohmann::json j;
  j["name"] = rig->name;
  j["source"] = rig->source;
  j["joint_count"] = sk.joints.size();
  nlohmann::json joints = nlohmann::json::array();
  for (size_t i = 0; i < sk.joints.size(); ++i) {
    const Joint& jt = sk.joints[i];
    nlohmann::json e = {{"index", i}, {"name", jt.name}, {"parent", jt.parent < 0 ? "" : sk.joints[size_t(jt.parent)].name},
                        {"rest_world_mm", vec(glm::dvec3(world[i][3]))}, {"radius_mm", jt.radius_mm}};
    if (jt.limits.enabled) e["limits_deg"] = {{"min", vec(jt.limits.min_deg)}, {"max", vec(jt.limits.max_deg)}};
    joints.push_back(e);
  }
  j["joints"] = joints;
  if (rig->skin) {
    j["skin"] = {{"vertices", rig->skin->mesh.vertex_count()}, {"triangles", rig->skin->mesh.triangle_count()}};
  }
  const BreathingDesc& b = rig->breathing;
  j["breathing"] = {{"chest_joint", b.chest_joint}, {"period_s", b.period_s}, {"chest_scale", b.chest_scale},
                    {"organ_shift_mm", b.organ_shift_mm}, {"chest_expansion_mm", b.chest_expansion_mm}};
  if (field) {
    j["breathing"]["resolved"] = {{"pelvis_z_mm", field->pelvis_z_mm}, {"diaphragm_z_mm", field->diaphragm_z_mm},
                                  {"top_z_mm", field->top_z_mm},
                                  {"trunk_axis_xy_mm", {field->trunk_axis_point_mm.x, field->trunk_axis_point_mm.y}},
                                  {"trunk_half_depth_mm", field->trunk_half_depth_mm},
                                  {"trunk_half_width_mm", field->trunk_radius_mm}};
  } else {
    j["breathing"]["error"] = field.error().message;
  }
  if (args->has("--json")) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "rig '" << rig->name << "' (" << rig->source << "): " << sk.joints.size() << " joints\n";
  for (size_t i = 0; i < sk.joints.size(); ++i) {
    const Joint& jt = sk.joints[i];
    const glm::dvec3 p(world[i][3]);
    char line[256];
    std::snprintf(line, sizeof line, "  %2zu %-12s parent %-12s at (%7.1f, %7.1f, %7.1f) mm  r %5.1f", i, jt.name.c_str(),
                  jt.parent < 0 ? "-" : sk.joints[size_t(jt.parent)].name.c_str(), p.x, p.y, p.z, jt.radius_mm);
    std::cout << line;
    if (jt.limits.enabled) {
      std::snprintf(line, sizeof line, "  limits x [%g, %g] y [%g, %g] z [%g, %g]", jt.limits.min_deg.x, jt.limits.max_deg.x,
                    jt.limits.min_deg.y, jt.limits.max_deg.y, jt.limits.min_deg.z, jt.limits.max_deg.z);
      std::cout << line;
    }
    std::cout << "\n";
  }
  if (rig->skin) std::cout << "skin mesh: " << rig->skin->mesh.vertex_count() << " vertices, " << rig->skin->mesh.triangle_count() << " triangles\n";
  if (field) {
    std::cout << "breathing: organs shift " << b.organ_shift_mm << " mm between z " << field->pelvis_z_mm << " and "
              << field->top_z_mm << " (diaphragm " << field->diaphragm_z_mm << "), chest out " << b.chest_expansion_mm
              << " mm; trunk ellipse " << field->trunk_half_depth_mm << " x " << field->trunk_radius_mm << " mm\n";
  } else {
    std::cout << "breathing: " << field.error().message << "\n";
  }
  return 0;
}

}  // namespace

int cmd_rig(int argc, char** argv) {
  if (argc < 3) return report("rig", fail(ErrorCode::InvalidArgument, kUsage));
  const std::string sub = argv[2];
  if (sub == "make-phantom") return make_phantom(argc, argv);
  if (sub == "info") return info(argc, argv);
  if (sub == "make") return make(argc, argv);
  return report("rig", fail(ErrorCode::InvalidArgument, "unknown subcommand '", sub, "'; ", kUsage));
}

}  // namespace sonovox::cli
