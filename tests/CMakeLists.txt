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

add_subdirectory(volume)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/gpu/CMakeLists.txt AND TARGET sonovox_gpu)
  add_subdirectory(gpu)
endif()
add_subdirectory(cli)
sonovox_add_subsystem_dirs()
# Hosts' tests (C ABI, Python package) when their folders exist.
if(SONOVOX_WITH_SUBSYSTEMS)
  foreach(sub capi python robust)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
      add_subdirectory(${sub})
    endif()
  endforeach()
endif()
