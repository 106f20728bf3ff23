#pragma once
namespace sonovox::cli {
int cmd_info(int argc, char** argv);     // sonovox info BODY [--json] | info --gpu [--json]
int cmd_convert(int argc, char** argv);  // sonovox convert BODY OUT.vdb
int cmd_slice(int argc, char** argv);    // sonovox slice BODY --origin … --out labels.png
int gpu_info_command(bool json);
int cmd_mesh(int argc, char** argv);     // sonovox mesh … (plugins/cli/cmd_mesh.cpp, engine/mesh)
int cmd_scan(int argc, char** argv);     // sonovox scan … (plugins/cli/cmd_scan.cpp, engine/ultrasound)         // sonovox info --gpu (plugins/cli/cmd_gpu.cpp)
}  // namespace sonovox::cli
