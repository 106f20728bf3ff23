# sonovox: the command-line host. Every command is a plugins/cli/cmd_<name>.cpp defining
# `int cmd_<name>(int, char**)` (commands.h); the posed-body options (rig_options.cpp) and probe options
# (probe_options.cpp) are shared by the commands that take a body or a probe.
add_executable(sonovox main.cpp cli_util.cpp probe_options.cpp rig_options.cpp
  cmd_info.cpp cmd_convert.cpp cmd_slice.cpp cmd_gpu.cpp cmd_mesh.cpp cmd_scan.cpp cmd_pose.cpp cmd_rig.cpp
  cmd_render.cpp cmd_sim.cpp cmd_batch.cpp cmd_landmarks.cpp cmd_exercise.cpp)
target_link_libraries(sonovox PRIVATE sonovox_training sonovox_session sonovox_render sonovox_rig sonovox_ultrasound sonovox_mesh
                                      sonovox_volume sonovox_gpu nlohmann_json::nlohmann_json)
