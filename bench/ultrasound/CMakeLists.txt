# bench_scan: B-mode frames per second on the phantom (static body, and with a per-sample mapping pass).
if(TARGET sonovox_ultrasound)
  add_executable(bench_scan bench_scan.cpp)
  target_link_libraries(bench_scan PRIVATE sonovox_ultrasound nlohmann_json::nlohmann_json)
  if(TARGET sonovox_rig)  # the "posed" mode: the rig's inverse mapping of every sample
    target_link_libraries(bench_scan PRIVATE sonovox_rig)
    target_compile_definitions(bench_scan PRIVATE SONOVOX_HAVE_RIG=1)
  endif()
endif()
