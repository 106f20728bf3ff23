# sonovox_rig: glTF rigs, poses, breathing, automatic weights (ownership field), GPU/CPU skinning and the
# posed -> rest mapping of sample points (sphere / hull / inverse). Sources and shaders (shaders/rig_*.comp)
# are globbed so that the pieces of this subsystem can land one by one.
get_filename_component(SONOVOX_RIG_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
find_package(TinyGLTF REQUIRED)
find_package(Qhull REQUIRED)  # convex hull colliders of the seed's "hull" mapping (libqhull-dev)

file(GLOB SONOVOX_RIG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT SONOVOX_RIG_SOURCES)
  return()
endif()
file(GLOB SONOVOX_RIG_SHADERS CONFIGURE_DEPENDS ${SONOVOX_RIG_ROOT}/shaders/rig_*.comp)
sonovox_add_shaders(TARGET sonovox_rig_shaders SOURCES ${SONOVOX_RIG_SHADERS} INCLUDES ${NANOVDB_INCLUDE_DIR})

add_library(sonovox_rig STATIC ${SONOVOX_RIG_SOURCES})
target_include_directories(sonovox_rig
  PUBLIC ${SONOVOX_RIG_ROOT}/engine/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${SONOVOX_RIG_ROOT}/engine)
target_link_libraries(sonovox_rig
  PUBLIC sonovox_mesh sonovox_volume sonovox_gpu glm::glm
  PRIVATE sonovox_rig_shaders sonovox_core sonovox_assets TBB::tbb TinyGLTF::TinyGLTF
          nlohmann_json::nlohmann_json Qhull::qhull_r)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(sonovox_rig PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
endif()
