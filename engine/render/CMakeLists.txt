# sonovox_render: the 3D view (graphics pipelines over engine/gpu), body display meshes, cameras, and the
# posed display meshes (posed_scene.cpp: the rig's GpuSkinner over the decimated skin and tissue layers).
# Shaders: shaders/render_*.vert / .frag, compiled and embedded like the compute shaders.
get_filename_component(SONOVOX_RENDER_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
file(GLOB SONOVOX_RENDER_SHADERS CONFIGURE_DEPENDS ${SONOVOX_RENDER_ROOT}/shaders/render_*.vert
     ${SONOVOX_RENDER_ROOT}/shaders/render_*.frag ${SONOVOX_RENDER_ROOT}/shaders/render_*.comp)
sonovox_add_shaders(TARGET sonovox_render_shaders SOURCES ${SONOVOX_RENDER_SHADERS})

add_library(sonovox_render STATIC
  camera.cpp
  mesh.cpp
  renderer.cpp
  targets.cpp
  body_scene.cpp
  posed_scene.cpp)
target_include_directories(sonovox_render
  PUBLIC ${SONOVOX_RENDER_ROOT}/engine/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${SONOVOX_RENDER_ROOT}/engine)
target_link_libraries(sonovox_render
  PUBLIC sonovox_gpu sonovox_mesh sonovox_ultrasound sonovox_volume sonovox_rig glm::glm
  PRIVATE sonovox_render_shaders sonovox_core)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(sonovox_render PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
endif()
