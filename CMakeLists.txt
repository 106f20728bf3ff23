cmake_minimum_required(VERSION 3.25)
project(sonovox VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SONOVOX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SONOVOX_BUILD_TESTS "Build the test suite" ON)
option(SONOVOX_BUILD_BENCH "Build the benchmarks" ON)
option(SONOVOX_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; everything with ASan+UBSan; scripts/fuzz)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

if(SONOVOX_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SONOVOX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SONOVOX_FUZZ=ON needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++; see scripts/fuzz")
  endif()
  # Alignment reports are recoverable so that tests/fuzz/ubsan.supp can silence one in oneTBB's headers
  # (docs/RELIABILITY.md, finding 5); every other UBSan report stops the run.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -fsanitize-recover=alignment)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- dependencies (all from Debian 12 packages; see scripts/setup) -------------------------------
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(TBB REQUIRED)
find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
# blosc (libblosc-dev; OpenVDB's own codec): engine/volume/vdb_layout.cpp checks .vdb payloads with it.
find_library(SONOVOX_BLOSC_LIBRARY blosc REQUIRED)
find_path(SONOVOX_BLOSC_INCLUDE_DIR blosc.h REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_path(NANOVDB_INCLUDE_DIR nanovdb/PNanoVDB.h REQUIRED)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SonovoxEmbed)

add_subdirectory(shaders)
add_subdirectory(assets)
add_subdirectory(engine)
add_subdirectory(plugins)

if(SONOVOX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SONOVOX_BUILD_BENCH)
  add_subdirectory(bench)
elseif(SONOVOX_BUILD_TESTS)
  # The soak's short ctest runs in every test build, the sanitizer build (no benchmarks) included.
  add_subdirectory(bench/soak)
endif()
if(SONOVOX_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# cmake --install, the exported CMake package, sonovox.pc and the CPack .deb (scripts/package).
include(SonovoxInstall)
