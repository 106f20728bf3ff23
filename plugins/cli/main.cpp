// sonovox: the command-line host of the engine.
#include <cstring>
#include <exception>
#include <iostream>
#include <string>

#include "commands.h"

namespace {

void usage(std::ostream& os) {
  os << "usage: sonovox <command> [args]\n"
        "  info BODY [--json]        voxel counts, labels, memory and load time of a body\n"
        "  info --gpu [--json]       the Vulkan device and driver sonovox would use\n"
        "  convert BODY OUT.vdb      write a body as a .vdb label grid\n"
        "  landmarks BODY [--tissue NAME]... [--interface A:B]... [--json]\n"
        "                            organs' pieces (centroid, axes, volume) and interfaces, from the labels\n"
        "  exercise list [BODY] [--json]   the shipped exercises (standard views); with BODY, their targets on it\n"
        "  exercise score BODY --exercise ID --at X,Y,Z --beam X,Y,Z --lateral X,Y,Z [--snap-to-skin] [--json]\n"
        "                            how well a probe placement shows an exercise's target plane (0..100)\n"
        "  slice BODY --origin X,Y,Z --normal X,Y,Z --up X,Y,Z --size W,H --pixel-mm S --out L.png [--color C.png]\n"
        "                            label image of a plane in any orientation (nearest label per pixel)\n"
        "  mesh BODY --method mc|greedy|cubes [--skin | --all] --out MESH.glb|.ply\n"
        "                            surface meshes of the skin or every tissue layer\n"
        "  scan BODY [--rig R --pose P --breath B] --probe convex|linear|phased --at X,Y,Z --beam X,Y,Z\n"
        "       --lateral X,Y,Z [--snap-to-skin] --out us.png [--labels L.png] [--json]\n"
        "                            one B-mode frame (posed and breathing with a rig)\n"
        "  render BODY [--rig R --pose P] [--probe ... --at ...] --size W,H --out view.png\n"
        "                            a headless 3D view of the body (and the probe's fan)\n"
        "  sim BODY [--rig R --pose P --breathing]   the simulator window (sonovox-sim)\n"
        "  pose BODY --rig RIG.gltf --pose POSE.json [--breath PHASE] --out posed.glb\n"
        "                            the body's skin and tissue layers in a pose, breathing at PHASE (0..1)\n"
        "  rig make-phantom --out RIG.gltf | rig info RIG.gltf [--json]\n"
        "                            make the phantom's rig; list a rig's joints, limits and breathing\n"
        "  batch BODY [--rig R] (--plan PLAN.jsonl | --random N --seed S) --out DIR [--shard I/N] [--resume]\n"
        "                            labelled datasets: image, label image and JSON record per frame, an index\n"
        "BODY: phantom[:VOXEL_MM] | a folder of PNG label slices | a .vdb file\n"
        "Environment: SONOVOX_GPU=<name substring> forces a Vulkan device; SONOVOX_VALIDATION=1 turns on\n"
        "the validation layers.\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    usage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "info") return sonovox::cli::cmd_info(argc, argv);
    if (cmd == "convert") return sonovox::cli::cmd_convert(argc, argv);
    if (cmd == "landmarks") return sonovox::cli::cmd_landmarks(argc, argv);
    if (cmd == "exercise") return sonovox::cli::cmd_exercise(argc, argv);
    if (cmd == "slice") return sonovox::cli::cmd_slice(argc, argv);
    if (cmd == "mesh") return sonovox::cli::cmd_mesh(argc, argv);
    if (cmd == "scan") return sonovox::cli::cmd_scan(argc, argv);
    if (cmd == "pose") return sonovox::cli::cmd_pose(argc, argv);
    if (cmd == "rig") return sonovox::cli::cmd_rig(argc, argv);
    if (cmd == "render") return sonovox::cli::cmd_render(argc, argv);
    if (cmd == "sim") return sonovox::cli::cmd_sim(argc, argv);
    if (cmd == "batch") return sonovox::cli::cmd_batch(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "sonovox " << cmd << ": internal error: " << e.what() << "\n";
    return 70;
  }
  std::cerr << "sonovox: unknown command '" << cmd << "'\n";
  usage(std::cerr);
  return 2;
}
