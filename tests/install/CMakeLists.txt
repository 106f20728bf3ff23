# sonovox installed like a library (cmake/SonovoxInstall.cmake): `cmake --install` into a temporary prefix and
# the .deb made by CPack, each used as a host project would (install_test.sh, deb_test.sh, consumer/). The
# pip install of plugins/python builds the whole engine (minutes): pip_install.sh, run by hand.
# Not in sanitizer builds: an ASan libsonovox cannot be loaded by the uninstrumented consumer, and packages
# are made from normal builds.
if(NOT TARGET libsonovox OR NOT TARGET sonovox OR SONOVOX_SANITIZE)
  return()
endif()
include(GNUInstallDirs)
find_program(SONOVOX_BASH bash REQUIRED)
set(_env "SONOVOX_VALIDATION=1;CMAKE=${CMAKE_COMMAND};CPACK=${CMAKE_CPACK_COMMAND};CC=${CMAKE_C_COMPILER}")

add_test(NAME "install: cmake --install tree, find_package and pkg-config consumers scan, installed CLI runs"
  COMMAND ${SONOVOX_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_VERSION}
          ${CMAKE_INSTALL_LIBDIR})
set_tests_properties("install: cmake --install tree, find_package and pkg-config consumers scan, installed CLI runs"
  PROPERTIES LABELS "install;gpu" TIMEOUT 300 ENVIRONMENT "${_env}")

# The .deb lays the same tree out under /usr (CMAKE_INSTALL_LIBDIR as configured: lib for the default prefix).
add_test(NAME "install: .deb from cpack (Depends, shlibs, unpacked tree, CLI, consumers)"
  COMMAND ${SONOVOX_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_VERSION}
          ${CMAKE_INSTALL_LIBDIR})
set_tests_properties("install: .deb from cpack (Depends, shlibs, unpacked tree, CLI, consumers)"
  PROPERTIES LABELS "install;gpu" TIMEOUT 300 SKIP_RETURN_CODE 77 ENVIRONMENT "${_env}")
