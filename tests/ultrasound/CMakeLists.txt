# Ultrasound tests: CPU-only tests of the probe geometry and model internals (test_ultrasound_cpu) apart
# from Vulkan tests of the image formation on purpose-made phantoms (test_ultrasound, on lavapipe).
# Every Vulkan test runs with validation on and fails on any validation message.
get_filename_component(SONOVOX_US_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

add_executable(test_ultrasound_cpu test_probe.cpp)
target_include_directories(test_ultrasound_cpu PRIVATE ${SONOVOX_US_ROOT}/engine)  # ultrasound/ultrasound_internal.h
target_link_libraries(test_ultrasound_cpu PRIVATE sonovox_ultrasound sonovox_test_common)
catch_discover_tests(test_ultrasound_cpu DISCOVERY_MODE PRE_TEST TEST_PREFIX "ultrasound: "
  PROPERTIES LABELS "ultrasound")

add_executable(test_ultrasound test_physics.cpp test_speckle.cpp test_speckle_motion.cpp test_image.cpp test_cli.cpp)
target_include_directories(test_ultrasound PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${SONOVOX_US_ROOT}/tests/gpu
                                                   ${SONOVOX_US_ROOT}/engine)
target_link_libraries(test_ultrasound PRIVATE sonovox_ultrasound sonovox_test_common nlohmann_json::nlohmann_json)
target_compile_definitions(test_ultrasound PRIVATE
  SONOVOX_US_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
add_dependencies(test_ultrasound sonovox)
catch_discover_tests(test_ultrasound DISCOVERY_MODE PRE_TEST TEST_PREFIX "ultrasound: "
  PROPERTIES LABELS "ultrasound;gpu" TIMEOUT 600)
