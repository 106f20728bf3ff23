// sonovox-sim [BODY] [--rig R] [--pose P] [--mapping M] [--breathing] [--breath-period S] [--replay input.txt] [--screenshot out.png --frames N] [--size W,H]
//             [--msaa 1|2|4 (default: 1 on a CPU device, 4 on a GPU)] [--skin-triangles N] [--no-tissues] [--bench]
//             [--scan-image W,H (B-mode image pixels; default: the B-mode panel's size)]
// (`sonovox sim ...` runs this program.)
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>

#include "sim_app.h"

namespace sonovox::sim {

int sim_main(int argc, char** argv) {
  SimOptions o;
  bool have_body = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string v;
    bool ok = true;
    if (a == "--rig") ok = value(o.rig);
    else if (a == "--pose") ok = value(o.pose);
    else if (a == "--mapping") ok = value(o.mapping);
    else if (a == "--breathing") o.breathing = true;
    else if (a == "--breath-period") { ok = value(v) && (o.breath_period_s = std::atof(v.c_str())) > 0; }
    else if (a == "--replay") ok = value(o.replay);
    else if (a == "--screenshot") ok = value(o.screenshot);
    else if (a == "--frames") { ok = value(v) && (o.frames = std::atoi(v.c_str())) > 0; }
    else if (a == "--size") {
      ok = value(v) && std::sscanf(v.c_str(), "%d,%d", &o.width, &o.height) == 2 && o.width > 0 && o.height > 0;
    } else if (a == "--msaa") { ok = value(v) && ((o.msaa = std::atoi(v.c_str())) == 1 || o.msaa == 2 || o.msaa == 4); }
    else if (a == "--skin-triangles") { ok = value(v); o.skin_triangles = size_t(std::atol(v.c_str())); }
    else if (a == "--scan-image") {
      ok = value(v) && std::sscanf(v.c_str(), "%d,%d", &o.scan_width, &o.scan_height) == 2 && o.scan_width >= 16 &&
           o.scan_height >= 16 && o.scan_width <= 4096 && o.scan_height <= 4096;
    } else if (a == "--no-tissues") o.tissues = false;
    else if (a == "--bench") o.bench = true;
    else if (a == "--help" || a == "-h") {
      std::cout << "usage: sonovox sim [BODY] [--rig R] [--pose P] [--mapping sphere|hull|inverse] [--breathing] "
                   "[--breath-period S] [--replay input.txt] [--screenshot out.png --frames N] "
                   "[--size W,H] [--msaa 1|2|4] [--skin-triangles N] [--scan-image W,H] [--no-tissues] [--bench]\n";
      return 0;
    } else if (a.rfind("--", 0) == 0) {
      std::cerr << "sonovox sim: unknown option '" << a << "'\n";
      return 2;
    } else if (!have_body) {
      o.body = a;
      have_body = true;
    } else {
      std::cerr << "sonovox sim: more than one BODY ('" << o.body << "', '" << a << "')\n";
      return 2;
    }
    if (!ok) {
      std::cerr << "sonovox sim: bad or missing value for " << a << "\n";
      return 2;
    }
  }
  if (!o.screenshot.empty() && o.frames == 0) {
    std::cerr << "sonovox sim: --screenshot needs --frames N (the frame after which it is taken)\n";
    return 2;
  }
  return run_sim(o);
}

}  // namespace sonovox::sim

int main(int argc, char** argv) {
  try {
    return sonovox::sim::sim_main(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "sonovox sim: internal error: " << e.what() << "\n";
    return 70;
  }
}
