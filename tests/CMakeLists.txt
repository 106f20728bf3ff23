find_package(Catch2 3 REQUIRED)
include(Catch)

# Shared helpers for every test executable: where ../shared is, temporary folders, PNG writers.
add_library(sonovox_test_common INTERFACE)
target_include_directories(sonovox_test_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common
                                                         ${CMAKE_SOURCE_DIR}/engine)
target_compile_definitions(sonovox_test_common INTERFACE
  SONOVOX_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
  SONOVOX_BUILD_DIR="${CMAKE_BINARY_DIR}"
  SONOVOX_CLI="$<TARGET_FILE:sonovox>")
target_link_libraries(sonovox_test_common INTERFACE Catch2::Catch2WithMain)

# One folder per stage, then the hosts' tests (C ABI, Python package, robustness, the installed tree and .deb).
foreach(sub volume gpu cli mesh ultrasound rig render capi python robust install training)
  add_subdirectory(${sub})
endforeach()
