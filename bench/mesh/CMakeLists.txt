# bench_mesh: one meshing measurement per process (bench/mesh/bench_mesh.py drives it and VTK's peers).
add_executable(bench_mesh bench_mesh.cpp)
target_include_directories(bench_mesh PRIVATE ${CMAKE_SOURCE_DIR}/engine)
target_link_libraries(bench_mesh PRIVATE sonovox_mesh sonovox_volume sonovox_gpu OpenVDB::openvdb TBB::tbb
  nlohmann_json::nlohmann_json)
