#pragma once
namespace sonovox::cli {
int cmd_info(int argc, char** argv);     // sonovox info BODY [--json] | info --gpu [--json]
int cmd_convert(int argc, char** argv);  // sonovox convert BODY OUT.vdb
int cmd_landmarks(int argc, char** argv);  // sonovox landmarks BODY [--tissue T]... [--interface A:B]... [--json]
int cmd_exercise(int argc, char** argv);  // sonovox exercise list [BODY] | score BODY --exercise ID --at …
int cmd_slice(int argc, char** argv);    // sonovox slice BODY --origin … --out labels.png
int gpu_info_command(bool json);
int cmd_mesh(int argc, char** argv);     // sonovox mesh … (plugins/cli/cmd_mesh.cpp, engine/mesh)
int cmd_scan(int argc, char** argv);     // sonovox scan … (plugins/cli/cmd_scan.cpp, engine/ultrasound)         // sonovox info --gpu (plugins/cli/cmd_gpu.cpp)
int cmd_render(int argc, char** argv);   // sonovox render … (plugins/cli/cmd_render.cpp, engine/render)
int cmd_sim(int argc, char** argv);      // sonovox sim … (plugins/cli/cmd_sim.cpp: runs sonovox-sim)
int cmd_pose(int argc, char** argv);     // sonovox pose BODY --rig … --pose … --out posed.glb (plugins/cli/cmd_pose.cpp)
int cmd_rig(int argc, char** argv);      // sonovox rig make-phantom | info (plugins/cli/cmd_rig.cpp)
int cmd_batch(int argc, char** argv);    // sonovox batch BODY … --out DIR (plugins/cli/cmd_batch.cpp, labelled datasets)
}  // namespace sonovox::cli
