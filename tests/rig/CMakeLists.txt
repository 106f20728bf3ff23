# Rig tests: cpu_*.cpp -> test_rig (CPU only), gpu_*.cpp -> test_rig_gpu (Vulkan on lavapipe, validation on:
# any validation message fails the test). Globbed so the subsystem's pieces can land one by one.
file(GLOB RIG_CPU_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpu_*.cpp)
file(GLOB RIG_GPU_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gpu_*.cpp)
set(RIG_TEST_INCLUDES ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/tests/gpu ${CMAKE_SOURCE_DIR}/tests/ultrasound
                      ${CMAKE_SOURCE_DIR}/engine)
set(RIG_TEST_DEFS SONOVOX_ASSETS_DIR="${CMAKE_SOURCE_DIR}/assets")
if(RIG_CPU_TESTS)
  add_executable(test_rig ${RIG_CPU_TESTS})
  target_include_directories(test_rig PRIVATE ${RIG_TEST_INCLUDES})
  target_compile_definitions(test_rig PRIVATE ${RIG_TEST_DEFS})
  target_link_libraries(test_rig PRIVATE sonovox_session sonovox_rig sonovox_test_common nlohmann_json::nlohmann_json)
  add_dependencies(test_rig sonovox)
  catch_discover_tests(test_rig DISCOVERY_MODE PRE_TEST TEST_PREFIX "rig: " PROPERTIES LABELS "rig" TIMEOUT 900)
endif()
if(RIG_GPU_TESTS)
  add_executable(test_rig_gpu ${RIG_GPU_TESTS})
  target_include_directories(test_rig_gpu PRIVATE ${RIG_TEST_INCLUDES})
  target_compile_definitions(test_rig_gpu PRIVATE ${RIG_TEST_DEFS})
  target_link_libraries(test_rig_gpu PRIVATE sonovox_session sonovox_rig sonovox_test_common nlohmann_json::nlohmann_json)
  add_dependencies(test_rig_gpu sonovox)
  catch_discover_tests(test_rig_gpu DISCOVERY_MODE PRE_TEST TEST_PREFIX "rig: "
    PROPERTIES LABELS "rig;gpu" TIMEOUT 900)
endif()
