# sonovox_mesh: cube / greedy voxel meshes, marching cubes (CPU reference and compute shaders), export.
# OpenVDB is included by two translation units only (voxel_faces.cpp, mc_bricks.cpp).
get_filename_component(SONOVOX_MESH_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
find_package(TinyGLTF REQUIRED)

sonovox_add_shaders(TARGET sonovox_mesh_shaders
  SOURCES ${SONOVOX_MESH_ROOT}/shaders/mc_labels.comp ${SONOVOX_MESH_ROOT}/shaders/mc_count.comp
          ${SONOVOX_MESH_ROOT}/shaders/mc_scan.comp ${SONOVOX_MESH_ROOT}/shaders/mc_emit.comp
          ${SONOVOX_MESH_ROOT}/shaders/mc_emit_bda.comp)

add_library(sonovox_mesh STATIC
  surface_mesh.cpp
  voxel_faces.cpp
  voxel_mesh.cpp
  mc_table.cpp
  mc_bricks.cpp
  mc_cpu.cpp
  mc_gpu.cpp
  mc_gpu_output.cpp
  mc_gpu_pairs.cpp
  mesh_io.cpp)
target_include_directories(sonovox_mesh
  PUBLIC ${SONOVOX_MESH_ROOT}/engine/include
  PRIVATE ${SONOVOX_MESH_ROOT}/engine)
target_link_libraries(sonovox_mesh
  PUBLIC sonovox_volume sonovox_gpu glm::glm
  PRIVATE sonovox_mesh_shaders TBB::tbb TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(sonovox_mesh PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
endif()
