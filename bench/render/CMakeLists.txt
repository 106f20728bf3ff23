# Render benchmarks: the headless 3D view (bench_render) and the simulator window (bench_window, needs
# the sim plugin and an X display such as Xvfb).
if(TARGET sonovox_render)
  add_executable(bench_render bench_render.cpp)
  target_link_libraries(bench_render PRIVATE sonovox_render nlohmann_json::nlohmann_json)
endif()
