# Benchmarks: run by hand or by bench/*.py; never timed assertions in tests.
add_executable(bench_load bench_load.cpp)
target_link_libraries(bench_load PRIVATE sonovox_volume TBB::tbb nlohmann_json::nlohmann_json)
foreach(sub mesh ultrasound rig render batch soak)
  add_subdirectory(${sub})
endforeach()
