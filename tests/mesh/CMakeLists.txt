# test_mesh: CPU tests of engine/mesh (cube/greedy faces, marching cubes reference, export, CLI);
# test_mesh_gpu: the compute-shader marching cubes against the reference (Vulkan, validation on).
add_executable(test_mesh
  test_voxel_mesh.cpp
  test_marching_cubes.cpp
  test_mesh_io.cpp
  test_austinman_mesh.cpp
  test_cli_mesh.cpp)
target_include_directories(test_mesh PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_mesh PRIVATE sonovox_mesh sonovox_volume sonovox_test_common nlohmann_json::nlohmann_json)
add_dependencies(test_mesh sonovox)
catch_discover_tests(test_mesh DISCOVERY_MODE PRE_TEST TEST_PREFIX "mesh: " PROPERTIES LABELS "mesh" TIMEOUT 900)

add_executable(test_mesh_gpu test_mc_gpu.cpp)
target_include_directories(test_mesh_gpu PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/tests/gpu
  ${CMAKE_SOURCE_DIR}/engine)
target_link_libraries(test_mesh_gpu PRIVATE sonovox_mesh sonovox_volume sonovox_gpu sonovox_test_common)
catch_discover_tests(test_mesh_gpu DISCOVERY_MODE PRE_TEST TEST_PREFIX "mesh: " PROPERTIES LABELS "mesh;gpu" TIMEOUT 600)
