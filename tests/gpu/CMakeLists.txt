# test_gpu: Vulkan tests of engine/gpu (they run on lavapipe without a GPU) plus CPU-only tests of its
# internals (tag [cpu]). Every Vulkan test runs with validation on and fails on any validation message.
include(Catch)

get_filename_component(SONOVOX_GPU_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
sonovox_add_shaders(TARGET sonovox_gpu_test_shaders
  SOURCES ${SONOVOX_GPU_ROOT}/shaders/test_fill.comp ${SONOVOX_GPU_ROOT}/shaders/test_saxpy.comp)

add_executable(test_gpu
  test_borrowed.cpp
  test_buffer.cpp
  test_context.cpp
  test_device_ref.cpp
  test_dispatch.cpp
  test_image.cpp
  test_internal.cpp)
target_include_directories(test_gpu PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}
  ${SONOVOX_GPU_ROOT}/engine/gpu)  # private headers: the *_internal namespaces are tested directly
target_link_libraries(test_gpu PRIVATE sonovox_gpu sonovox_gpu_test_shaders nlohmann_json::nlohmann_json
  Catch2::Catch2WithMain)

# PRE_TEST: list the tests when ctest runs, not at build time (no Vulkan needed to build).
catch_discover_tests(test_gpu DISCOVERY_MODE PRE_TEST TEST_PREFIX "gpu: "
  PROPERTIES LABELS "gpu" TIMEOUT 300)

# test_gpu_nano: the NanoVDB grid sampled on the GPU against OpenVDB on the CPU. Apart from test_gpu
# because it needs engine/volume (OpenVDB) and the engine shaders.
add_executable(test_gpu_nano test_nano_sample.cpp)
target_include_directories(test_gpu_nano PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_gpu_nano PRIVATE sonovox_gpu sonovox_volume sonovox_shaders sonovox_test_common)
catch_discover_tests(test_gpu_nano DISCOVERY_MODE PRE_TEST TEST_PREFIX "gpu: "
  PROPERTIES LABELS "gpu" TIMEOUT 600)
