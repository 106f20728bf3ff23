# sonovox-sim: the simulator window (GLFW + Vulkan swapchain + Dear ImGui from Debian's libimgui-dev).
# `sonovox sim` (plugins/cli/cmd_sim.cpp) runs this executable from the same folder as `sonovox`.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SONOVOX_GLFW IMPORTED_TARGET glfw3)
pkg_check_modules(SONOVOX_IMGUI IMPORTED_TARGET imgui)
if(NOT TARGET sonovox_render OR NOT SONOVOX_GLFW_FOUND OR NOT SONOVOX_IMGUI_FOUND)
  message(STATUS "sonovox-sim: not built (needs sonovox_render, glfw3 and imgui via pkg-config)")
  return()
endif()
add_executable(sonovox-sim sim_main.cpp sim_app.cpp sim_input.cpp sim_frame.cpp sim_ui.cpp sim_window.cpp sim_replay.cpp
                           sim_rig.cpp)
# Debian's imgui.pc puts the backends under <include>/imgui/backends.
target_include_directories(sonovox-sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${SONOVOX_IMGUI_INCLUDE_DIRS}
                                               ${SONOVOX_IMGUI_INCLUDEDIR}/backends /usr/include/imgui/backends)
target_link_libraries(sonovox-sim PRIVATE sonovox_render sonovox_session PkgConfig::SONOVOX_IMGUI PkgConfig::SONOVOX_GLFW
                                          nlohmann_json::nlohmann_json)
# The CLI finds sonovox-sim beside itself.
set_target_properties(sonovox-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/plugins/cli)
if(TARGET sonovox)
  add_dependencies(sonovox sonovox-sim)
endif()
