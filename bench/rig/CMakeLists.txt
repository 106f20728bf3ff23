# Rig benchmarks: every bench/rig/bench_*.cpp is one executable (skinning, mapping speed, mapping accuracy).
file(GLOB RIG_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${RIG_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/engine)
  target_link_libraries(${name} PRIVATE sonovox_rig nlohmann_json::nlohmann_json TBB::tbb)
endforeach()
