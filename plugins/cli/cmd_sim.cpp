// sonovox sim [BODY] [--rig R] [--replay input.txt] [--screenshot out.png --frames N] ...
// Runs the simulator window, sonovox-sim (plugins/sim), which sits beside this executable: the window
// host links GLFW and Dear ImGui, which the command-line tool does not need.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <vector>

#include "commands.h"

namespace sonovox::cli {

int cmd_sim(int argc, char** argv) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path sim = (ec ? std::filesystem::path(argv[0]) : self).parent_path() / "sonovox-sim";
  if (!std::filesystem::exists(sim, ec)) {
    std::cerr << "sonovox sim: " << sim.string() << " not found (built from plugins/sim when GLFW and "
                 "libimgui-dev are installed)\n";
    return 5;
  }
  std::vector<char*> args;
  std::string prog = sim.string();
  args.push_back(prog.data());
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  execv(prog.c_str(), args.data());
  std::cerr << "sonovox sim: cannot run " << prog << ": " << std::strerror(errno) << "\n";
  return 5;
}

}  // namespace sonovox::cli
