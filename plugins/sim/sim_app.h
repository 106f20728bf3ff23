#pragma once
// The simulator application: options, the frame loop, the ImGui panels and the probe/camera controls.
#include <string>

namespace sonovox::sim {

struct SimOptions {
  std::string body = "phantom";
  std::string rig;              // rig spec (path or built-in name; "none"); empty: "phantom" for the phantom, else none
  std::string pose = "rest";    // initial pose preset or pose file
  std::string mapping;          // initial mapping mode (sphere|hull|inverse; empty: inverse)
  bool breathing = false;       // start breathing
  double breath_period_s = 0;   // 0: the rig's period
  std::string replay;           // input replay file (sim_replay.h)
  std::string screenshot;       // PNG written after the last frame (with --frames)
  int frames = 0;               // 0: run until the window closes
  int width = 1280, height = 720;
  int msaa = 0;  // 1, 2 or 4 samples; 0: 1 on a CPU device (llvmpipe: 4x doubles the raster time), else 4
  size_t skin_triangles = 60'000;  // display skin budget (decimated marching-cubes skin)
  int scan_width = 0, scan_height = 0;  // B-mode image pixels; 0: the B-mode panel's size
  bool tissues = true;
  bool bench = false;           // print frame-time medians as JSON at exit
};

// Exit codes as the CLI's: 0 ok, 2 bad argument, 3 not found, 5 unsupported, ...
int run_sim(const SimOptions& options);
int sim_main(int argc, char** argv);

}  // namespace sonovox::sim
