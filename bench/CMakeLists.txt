# Benchmarks: run by hand or by bench/*.py; never timed assertions in tests.
add_executable(bench_load bench_load.cpp)
target_link_libraries(bench_load PRIVATE sonovox_volume TBB::tbb nlohmann_json::nlohmann_json)
sonovox_add_subsystem_dirs()
foreach(sub batch soak)
  if(SONOVOX_WITH_SUBSYSTEMS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
