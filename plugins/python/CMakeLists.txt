# The Python package (ctypes over libsonovox.so). `python_package` stages it with libsonovox.so beside the
# module in <build>/python/pkg (a setuptools project, pyproject-staged.toml), so
# `pip install --no-build-isolation <build>/python/pkg` gives a package that needs no SONOVOX_LIBRARY;
# tests/python installs it offline into a venv and runs pytest (ctest). `pip install ./plugins/python` builds
# the library itself instead (pyproject.toml: scikit-build-core over the top-level CMake project, SKBUILD).
set(SONOVOX_PYTHON_STAGE ${CMAKE_BINARY_DIR}/python/pkg CACHE INTERNAL "staged Python package")
file(GLOB _py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sonovox/*.py)
set(_stamp ${CMAKE_BINARY_DIR}/python/pkg.stamp)
add_custom_command(OUTPUT ${_stamp}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${SONOVOX_PYTHON_STAGE}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SONOVOX_PYTHON_STAGE}/sonovox
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/pyproject-staged.toml ${SONOVOX_PYTHON_STAGE}/pyproject.toml
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/README.md ${SONOVOX_PYTHON_STAGE}/
  COMMAND ${CMAKE_COMMAND} -E copy ${_py_sources} ${SONOVOX_PYTHON_STAGE}/sonovox/
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:libsonovox> ${SONOVOX_PYTHON_STAGE}/sonovox/libsonovox.so
  COMMAND ${CMAKE_COMMAND} -E touch ${_stamp}
  DEPENDS ${_py_sources} ${CMAKE_CURRENT_SOURCE_DIR}/pyproject-staged.toml libsonovox
  COMMENT "Staging the sonovox Python package with libsonovox.so")
add_custom_target(python_package ALL DEPENDS ${_stamp})
