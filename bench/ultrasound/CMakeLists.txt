# bench_scan: B-mode frames per second on the phantom: static body, a translation mapping pass, and posed +
# breathing through the rig's inverse mapping.
add_executable(bench_scan bench_scan.cpp)
target_link_libraries(bench_scan PRIVATE sonovox_session sonovox_ultrasound sonovox_rig nlohmann_json::nlohmann_json)
