#include <chrono>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "sonovox/volume/body.h"
#include "sonovox/gpu/context.h"

namespace sonovox::cli {

namespace {

nlohmann::json volume_json(const LabelVolume& v, double load_seconds) {
  nlohmann::json j;
  const IndexBox box = v.active_bbox();
  const glm::ivec3 d = box.dims();
  const double s = v.voxel_mm();
  j["dims"] = {d.x, d.y, d.z};
  j["voxel_mm"] = s;
  j["active_voxels"] = v.active_voxels();
  const auto hist = v.label_histogram();
  nlohmann::json labels = nlohmann::json::object();
  nlohmann::json names = nlohmann::json::object();
  for (int g = 1; g < 256; ++g) {
    if (!hist[g]) continue;
    labels[std::to_string(g)] = hist[g];
    const TissueProperties* t = v.tissues().find(uint8_t(g));
    names[std::to_string(g)] = t ? t->name : "?";
  }
  j["labels"] = labels;
  j["label_names"] = names;
  j["memory_bytes"] = v.memory_bytes();
  j["leaf_nodes"] = v.leaf_count();
  j["load_seconds"] = load_seconds;
  const glm::dvec3 o = v.origin_mm();
  j["origin_mm"] = {o.x, o.y, o.z};
  if (!box.empty()) {
    // Outer faces of the active voxels, in world mm.
    const glm::dvec3 lo = v.index_to_world(glm::dvec3(box.min)) - s / 2;
    const glm::dvec3 hi = v.index_to_world(glm::dvec3(box.max)) + s / 2;
    j["bbox_mm"] = {{lo.x, lo.y, lo.z}, {hi.x, hi.y, hi.z}};
    j["bbox_index"] = {{box.min.x, box.min.y, box.min.z}, {box.max.x, box.max.y, box.max.z}};
  } else {
    j["bbox_mm"] = nullptr;
  }
  j["source"] = v.metadata().source;
  j["provenance"] = v.metadata().provenance;
  return j;
}

void print_text(const nlohmann::json& j) {
  std::cout << "source        " << j["source"].get<std::string>() << "\n"
            << "dims          " << j["dims"][0] << " x " << j["dims"][1] << " x " << j["dims"][2] << " voxels\n"
            << "voxel         " << j["voxel_mm"] << " mm\n"
            << "origin        " << j["origin_mm"].dump() << " mm\n"
            << "bbox          " << j["bbox_mm"].dump() << " mm\n"
            << "active voxels " << j["active_voxels"] << "\n"
            << "memory        " << j["memory_bytes"].get<uint64_t>() / 1e6 << " MB\n"
            << "load          " << j["load_seconds"] << " s\n"
            << "labels\n";
  for (int g = 1; g < 256; ++g) {  // numeric order (JSON objects sort their keys as text)
    const std::string key = std::to_string(g);
    if (!j["labels"].contains(key)) continue;
    std::cout << "  " << key << "\t" << j["label_names"][key].get<std::string>() << "\t" << j["labels"][key] << "\n";
  }
}

}  // namespace

int cmd_info(int argc, char** argv) {
  auto args = parse_args(argc, argv, 2, {"--json", "--gpu"});
  if (!args) return report("info", args.error());
  const bool json = args->has("--json");
  if (args->has("--gpu")) return gpu_info_command(json);
  if (args->positional.size() != 1) {
    return report("info", fail(ErrorCode::InvalidArgument, "usage: sonovox info BODY [--json] | sonovox info --gpu"));
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto body = load_body(args->positional[0], terminal_progress("loading"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  end_progress();
  if (!body) return report("info", body.error());
  const nlohmann::json j = volume_json(*body, seconds);
  if (json) {
    std::cout << j.dump(2) << "\n";
  } else {
    print_text(j);
  }
  return 0;
}

}  // namespace sonovox::cli
