add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE sonovox_volume sonovox_test_common nlohmann_json::nlohmann_json)
add_dependencies(test_cli sonovox)
catch_discover_tests(test_cli DISCOVERY_MODE PRE_TEST TEST_PREFIX "cli: ")

# Every posed host path of the CLI (batch/scan/render/pose with a rig) and a forced submit timeout: exit
# statuses, messages, nothing half-written. Debian's python3 + pytest, standard library only.
find_program(SONOVOX_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SONOVOX_PYTHON3)
  find_program(SONOVOX_PYTHON3 NAMES python3 REQUIRED)
endif()
foreach(part batch scan_render_pose timeout)
  if(part STREQUAL "batch")
    set(_k "batch and not timeout")
  elseif(part STREQUAL "timeout")
    set(_k "timeout")
  else()
    set(_k "not batch and not timeout")
  endif()
  add_test(NAME "cli: posed host paths (${part}; pytest)"
    COMMAND ${SONOVOX_PYTHON3} -m pytest -q -p no:cacheprovider -k "${_k}" ${CMAKE_CURRENT_SOURCE_DIR}/test_posed_hosts.py)
  set_tests_properties("cli: posed host paths (${part}; pytest)" PROPERTIES
    LABELS "cli;gpu;rig" TIMEOUT 1500 ENVIRONMENT "SONOVOX_CLI=$<TARGET_FILE:sonovox>;SONOVOX_VALIDATION=1")
endforeach()
