# Tests of the C ABI (libsonovox.so): C hosts compiled as C99 (own device; a host's own Vulkan device and
# VkImage), bad arguments, the C++ engine API against the C ABI bit for bit, the header as C99/C++, the
# exported symbols; and of `sonovox batch` (test_batch.py, needs the CLI).
set(_capi_c_flags -std=c99 -pedantic -Werror -Wall -Wextra -Wno-unused-function)

foreach(t test_capi_host test_capi_bad_args test_capi_vulkan_host test_capi_rig)
  add_executable(${t} ${t}.c)
  set_source_files_properties(${t}.c PROPERTIES LANGUAGE C)
  target_compile_options(${t} PRIVATE ${_capi_c_flags})
  target_link_libraries(${t} PRIVATE libsonovox m)
endforeach()
target_link_libraries(test_capi_vulkan_host PRIVATE Vulkan::Vulkan)

add_executable(test_capi_cpp test_capi_cpp.cpp)
target_link_libraries(test_capi_cpp PRIVATE libsonovox sonovox_ultrasound sonovox_volume)

add_test(NAME "capi: C host scans the phantom end to end" COMMAND test_capi_host)
add_test(NAME "capi: C host with a rig (pose by name, breath, wrong destroy order refused)" COMMAND test_capi_rig)
add_test(NAME "capi: bad arguments return statuses and messages" COMMAND test_capi_bad_args)
add_test(NAME "capi: host-owned Vulkan device and VkImage" COMMAND test_capi_vulkan_host)
add_test(NAME "capi: C ABI matches the C++ Scanner bit for bit" COMMAND test_capi_cpp)
set_tests_properties("capi: C host scans the phantom end to end" "capi: bad arguments return statuses and messages"
  "capi: C host with a rig (pose by name, breath, wrong destroy order refused)"
  "capi: host-owned Vulkan device and VkImage" "capi: C ABI matches the C++ Scanner bit for bit"
  PROPERTIES LABELS "capi;gpu" TIMEOUT 600 ENVIRONMENT "SONOVOX_VALIDATION=1")

get_target_property(_capi_inc libsonovox INTERFACE_INCLUDE_DIRECTORIES)
add_test(NAME "capi: header compiles as C99 -pedantic"
  COMMAND ${CMAKE_C_COMPILER} ${_capi_c_flags} -fsyntax-only -I${_capi_inc} ${CMAKE_CURRENT_SOURCE_DIR}/header_check.c)
add_test(NAME "capi: header compiles as C++11 and C++20 -pedantic"
  COMMAND sh -c "${CMAKE_CXX_COMPILER} -x c++ -std=c++11 -pedantic -Werror -Wall -Wextra -fsyntax-only -I${_capi_inc} ${CMAKE_CURRENT_SOURCE_DIR}/header_check.c && ${CMAKE_CXX_COMPILER} -x c++ -std=c++20 -pedantic -Werror -Wall -Wextra -fsyntax-only -I${_capi_inc} ${CMAKE_CURRENT_SOURCE_DIR}/header_check.c")
find_program(SONOVOX_NM nm REQUIRED)
add_test(NAME "capi: libsonovox.so exports only svx_ symbols"
  COMMAND ${CMAKE_COMMAND} -DLIB=$<TARGET_FILE:libsonovox> -DNM=${SONOVOX_NM} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)
set_tests_properties("capi: header compiles as C99 -pedantic" "capi: header compiles as C++11 and C++20 -pedantic"
  "capi: libsonovox.so exports only svx_ symbols" PROPERTIES LABELS "capi")

add_custom_target(capi_tests DEPENDS test_capi_rig test_capi_host test_capi_bad_args test_capi_vulkan_host test_capi_cpp)

# `sonovox batch` (plugins/cli/cmd_batch.cpp): plan runs, resume after a kill, shards. Debian's python3 +
# pytest, standard library only.
if(TARGET sonovox)
  find_program(SONOVOX_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT SONOVOX_PYTHON3)
    find_program(SONOVOX_PYTHON3 NAMES python3 REQUIRED)
  endif()
  add_test(NAME "capi: sonovox batch (plan, resume, shards)"
    COMMAND ${SONOVOX_PYTHON3} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_batch.py)
  set_tests_properties("capi: sonovox batch (plan, resume, shards)" PROPERTIES
    LABELS "capi;gpu;cli" TIMEOUT 900 ENVIRONMENT "SONOVOX_CLI=$<TARGET_FILE:sonovox>;SONOVOX_VALIDATION=1")
endif()
