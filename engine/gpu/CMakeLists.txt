# sonovox_gpu: the headless Vulkan core (context, RAII wrappers, transfers, dispatch helpers).
# Paths are taken relative to this folder so the library also builds when sonovox is itself a
# subproject (they equal ${CMAKE_SOURCE_DIR}/engine/include and ${CMAKE_SOURCE_DIR}/shaders at top level).
get_filename_component(SONOVOX_GPU_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

add_library(sonovox_gpu STATIC
  buffer.cpp
  command.cpp
  context.cpp
  descriptor.cpp
  device_info.cpp
  device_ref.cpp
  device_select.cpp
  dispatch.cpp
  fault.cpp
  graphics.cpp
  image.cpp
  pipeline.cpp
  timestamp.cpp
  transfer.cpp
  validation.cpp
  vk_util.cpp)

target_include_directories(sonovox_gpu
  PUBLIC ${SONOVOX_GPU_ROOT}/engine/include ${SONOVOX_GPU_ROOT}/shaders
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sonovox_gpu
  PUBLIC Vulkan::Vulkan glm::glm
  PRIVATE nlohmann_json::nlohmann_json)
target_compile_features(sonovox_gpu PUBLIC cxx_std_20)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(sonovox_gpu PRIVATE -Wall -Wextra -Wpedantic
    -Wno-missing-field-initializers)  # `VkFooInfo info{VK_STRUCTURE_TYPE_FOO}` zero-fills the rest on purpose
endif()
