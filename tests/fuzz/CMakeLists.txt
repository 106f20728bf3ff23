# libFuzzer targets (configured only with SONOVOX_FUZZ=ON and clang; built and run by scripts/fuzz).
# The engine libraries are compiled with -fsanitize=fuzzer-no-link,address,undefined in that mode (top-level
# CMakeLists.txt); each target links libFuzzer's main with -fsanitize=fuzzer. fuzz_seeds (a plain program)
# writes the seed corpora from the phantom and small synthetic cases, so no data files are committed.
get_filename_component(SONOVOX_FUZZ_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
set(SONOVOX_FUZZ_TARGETS)

function(sonovox_fuzz_target name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS;DEFS" ${ARGN})
  add_executable(${name} ${name}.cpp ${A_SOURCES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${SONOVOX_FUZZ_ROOT}/engine
                                             ${SONOVOX_FUZZ_ROOT}/plugins/cli)
  target_link_libraries(${name} PRIVATE ${A_LIBS})
  target_compile_definitions(${name} PRIVATE ${A_DEFS})
  set(SONOVOX_FUZZ_TARGETS ${SONOVOX_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

sonovox_fuzz_target(fuzz_png_slice LIBS sonovox_volume)
sonovox_fuzz_target(fuzz_png_stack LIBS sonovox_volume)
sonovox_fuzz_target(fuzz_vdb LIBS sonovox_volume)

set(_seed_libs sonovox_volume)
set(_seed_defs)
if(TARGET sonovox_rig)
  sonovox_fuzz_target(fuzz_gltf LIBS sonovox_rig)
  sonovox_fuzz_target(fuzz_pose LIBS sonovox_rig)
  list(APPEND _seed_libs sonovox_rig)
  list(APPEND _seed_defs SONOVOX_FUZZ_HAVE_RIG=1)
endif()
if(TARGET sonovox_ultrasound)
  # The scan command's option parsing (plugins/cli/probe_options.cpp) compiled in, with its helpers.
  sonovox_fuzz_target(fuzz_probe_args
    SOURCES ${SONOVOX_FUZZ_ROOT}/plugins/cli/cli_util.cpp ${SONOVOX_FUZZ_ROOT}/plugins/cli/probe_options.cpp
    LIBS sonovox_ultrasound sonovox_volume)
endif()
# The C ABI: its sources compiled into the target (a clang ASan shared library cannot link with
# -Wl,--no-undefined), with the same rig wiring as plugins/capi/CMakeLists.txt.
file(GLOB _capi_sources ${SONOVOX_FUZZ_ROOT}/plugins/capi/capi_*.cpp)
if(_capi_sources AND TARGET sonovox_ultrasound AND TARGET sonovox_mesh AND TARGET sonovox_rig)
  set(_capi_defs SONOVOX_CAPI_BUILD SONOVOX_VERSION_MAJOR=${PROJECT_VERSION_MAJOR}
      SONOVOX_VERSION_MINOR=${PROJECT_VERSION_MINOR} SONOVOX_VERSION_PATCH=${PROJECT_VERSION_PATCH}
      SONOVOX_VERSION_STRING="${PROJECT_VERSION}")
  sonovox_fuzz_target(fuzz_capi SOURCES ${_capi_sources}
    LIBS sonovox_session sonovox_rig sonovox_ultrasound sonovox_mesh sonovox_volume sonovox_gpu sonovox_core Vulkan::Vulkan
    DEFS ${_capi_defs})
  target_include_directories(fuzz_capi PRIVATE ${SONOVOX_FUZZ_ROOT}/plugins/capi
                                               ${SONOVOX_FUZZ_ROOT}/plugins/capi/include)
endif()

add_executable(fuzz_seeds fuzz_seeds.cpp)
target_include_directories(fuzz_seeds PRIVATE ${SONOVOX_FUZZ_ROOT}/engine)
target_link_libraries(fuzz_seeds PRIVATE ${_seed_libs})
target_compile_definitions(fuzz_seeds PRIVATE ${_seed_defs} SONOVOX_SOURCE_DIR="${SONOVOX_FUZZ_ROOT}")

add_custom_target(fuzz_all DEPENDS ${SONOVOX_FUZZ_TARGETS} fuzz_seeds)
file(WRITE ${CMAKE_BINARY_DIR}/fuzz_targets.txt "${SONOVOX_FUZZ_TARGETS}")
