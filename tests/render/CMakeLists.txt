# Render tests: CPU tests of the display meshes and plane geometry (test_render_cpu) and Vulkan tests of
# the 3D view (test_render: golden images on lavapipe, validation on, zero messages allowed).
# The simulator's window test (Xvfb, test_sim_window.cpp) is part of test_render when sonovox-sim is built.
get_filename_component(SONOVOX_RENDER_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

add_executable(test_render_cpu test_render_cpu.cpp)
target_include_directories(test_render_cpu PRIVATE ${SONOVOX_RENDER_ROOT}/engine)
target_link_libraries(test_render_cpu PRIVATE sonovox_render sonovox_test_common)
catch_discover_tests(test_render_cpu DISCOVERY_MODE PRE_TEST TEST_PREFIX "render: " PROPERTIES LABELS "render")

add_executable(test_render test_render_golden.cpp test_render_cli.cpp)
if(TARGET sonovox-sim)
  target_sources(test_render PRIVATE test_sim_window.cpp)
  add_dependencies(test_render sonovox-sim)
endif()
add_dependencies(test_render sonovox)  # test_render_cli.cpp runs the CLI
target_include_directories(test_render PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${SONOVOX_RENDER_ROOT}/tests/gpu
                                               ${SONOVOX_RENDER_ROOT}/engine)
target_link_libraries(test_render PRIVATE sonovox_render sonovox_session sonovox_test_common PNG::PNG nlohmann_json::nlohmann_json)
target_compile_definitions(test_render PRIVATE SONOVOX_RENDER_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
catch_discover_tests(test_render DISCOVERY_MODE PRE_TEST TEST_PREFIX "render: "
  PROPERTIES LABELS "render;gpu" TIMEOUT 900)
