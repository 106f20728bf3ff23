# Batch dataset throughput (docs/BENCHMARKS.md, "Batch datasets").
if(TARGET sonovox_ultrasound)
  add_executable(bench_batch bench_batch.cpp)
  target_link_libraries(bench_batch PRIVATE sonovox_ultrasound sonovox_volume nlohmann_json::nlohmann_json)
endif()
