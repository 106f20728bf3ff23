# bench_scan: B-mode frames per second on the phantom (static body, and with a per-sample mapping pass).
if(TARGET sonovox_ultrasound)
  add_executable(bench_scan bench_scan.cpp)
  target_link_libraries(bench_scan PRIVATE sonovox_ultrasound nlohmann_json::nlohmann_json)
endif()
