# The bad-input catalogue (issue 8): every kind of malformed file, argument and output place, each case
# asserting the exact ErrorCode / CLI exit code, a message naming what and where, and that nothing was
# left half-written. Regression tests for fuzz findings live here too (robust_fuzz_regressions.cpp).
get_filename_component(SONOVOX_ROBUST_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
file(GLOB SONOVOX_ROBUST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/robust_*.cpp)
add_executable(test_robust ${SONOVOX_ROBUST_SOURCES})
target_include_directories(test_robust PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${SONOVOX_ROBUST_ROOT}/tests/rig
                                               ${SONOVOX_ROBUST_ROOT}/engine ${NANOVDB_INCLUDE_DIR})
target_link_libraries(test_robust PRIVATE sonovox_session sonovox_rig sonovox_ultrasound sonovox_volume sonovox_test_common
                                          OpenVDB::openvdb TBB::tbb PNG::PNG nlohmann_json::nlohmann_json)
add_dependencies(test_robust sonovox)
catch_discover_tests(test_robust DISCOVERY_MODE PRE_TEST TEST_PREFIX "robust: "
  PROPERTIES LABELS "robust" TIMEOUT 600)
target_compile_definitions(test_robust PRIVATE SONOVOX_ROBUST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
