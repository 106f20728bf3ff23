# pytest tests of the Python package: a venv (system site packages: Debian's numpy, setuptools, pytest) gets
# the staged package by an offline `pip install --no-build-isolation --no-index`, then pytest runs in it.
# Debian's interpreter first: it is the one with python3-numpy/-pytest (a pyenv or other python3 on PATH
# usually has neither).
find_program(SONOVOX_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SONOVOX_PYTHON3)
  find_program(SONOVOX_PYTHON3 NAMES python3 REQUIRED)
endif()
set(_venv ${CMAKE_BINARY_DIR}/python/venv)
add_test(NAME "python: pip install offline into a venv"
  COMMAND sh -c "rm -rf '${_venv}' && '${SONOVOX_PYTHON3}' -m venv --system-site-packages '${_venv}' && '${_venv}/bin/python' -m pip install -q --no-build-isolation --no-index --no-deps '${SONOVOX_PYTHON_STAGE}'")
set_tests_properties("python: pip install offline into a venv" PROPERTIES
  FIXTURES_SETUP sonovox_python LABELS "python" TIMEOUT 300)
add_test(NAME "python: pytest tests/python"
  COMMAND ${_venv}/bin/python -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/python)
# An ASan build of libsonovox.so cannot be dlopen()ed by an uninstrumented python unless the sanitizer
# runtimes are preloaded; the interpreter's own allocations are not ours, so leak checking is off there
# (ASan's memory errors and UBSan still abort the test).
set(_py_sanitize_env "")
if(SONOVOX_SANITIZE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE _asan_rt OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so
                  OUTPUT_VARIABLE _ubsan_rt OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT EXISTS "${_asan_rt}" OR NOT EXISTS "${_ubsan_rt}")
    message(FATAL_ERROR "SONOVOX_SANITIZE: the compiler names no libasan.so/libubsan.so (got '${_asan_rt}', '${_ubsan_rt}')")
  endif()
  set(_py_sanitize_env "LD_PRELOAD=${_asan_rt}:${_ubsan_rt};ASAN_OPTIONS=detect_leaks=0:abort_on_error=0;")
endif()
set_tests_properties("python: pytest tests/python" PROPERTIES
  FIXTURES_REQUIRED sonovox_python LABELS "python;gpu" TIMEOUT 900
  ENVIRONMENT "${_py_sanitize_env}SONOVOX_VALIDATION=1;SONOVOX_PYTHON_SOURCE=${CMAKE_SOURCE_DIR}/plugins/python;SONOVOX_TEST_LIBRARY=$<TARGET_FILE:libsonovox>;SONOVOX_TEST_SCRATCH=${CMAKE_BINARY_DIR}/test-scratch/python")
