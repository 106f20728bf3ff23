# Install rules, the exported CMake package, pkg-config and the CPack .deb (issue 22: sonovox installable
# like a library). Included at the end of the top-level CMakeLists.txt, once every target exists.
#
#   cmake --install build --prefix P   → P/include/sonovox/{sonovox.h, volume/, gpu/, …}   (C ABI + engine headers,
#                                        P/include/sonovox/shared/*_shared.h                 the GPU structs they use)
#                                        P/lib/libsonovox.so → .so.0 → .so.0.1.0             (soname libsonovox.so.0)
#                                        P/bin/sonovox, P/bin/sonovox-sim                   (RPATH $ORIGIN/../lib)
#                                        P/lib/cmake/sonovox/sonovox{Config,ConfigVersion,Targets}.cmake
#                                        P/lib/pkgconfig/sonovox.pc
#   cpack --config build/CPackConfig.cmake → sonovox_<version>_amd64.deb (scripts/package)
#
# Only libsonovox is shared; the executables link the engine's static libraries and embed every shader, tissue
# table, rig and pose, so an installed tree needs no file of the source or build folders. The engine's static
# libraries are not installed, so its C++ headers document the engine's types but link against nothing here:
# the supported binary interface is the C ABI (sonovox::sonovox, sonovox.pc).
#
# Under scikit-build-core (SKBUILD, plugins/python/pyproject.toml) the only rule is the `python` component:
# libsonovox.so into the wheel's sonovox/ package folder, where plugins/python/sonovox/_capi.py looks first.
include(GNUInstallDirs)

if(SKBUILD)
  if(TARGET libsonovox)
    # A private copy loaded by path (ctypes): one file, no soname symlinks (a wheel would hold each as a copy).
    install(TARGETS libsonovox LIBRARY DESTINATION sonovox COMPONENT python)
  endif()
  return()
endif()

include(CMakePackageConfigHelpers)
set(SONOVOX_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/sonovox)
if(IS_ABSOLUTE "${CMAKE_INSTALL_BINDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  message(FATAL_ERROR "sonovox install: CMAKE_INSTALL_BINDIR/LIBDIR/INCLUDEDIR must be relative to the prefix "
                      "(got ${CMAKE_INSTALL_BINDIR}, ${CMAKE_INSTALL_LIBDIR}, ${CMAKE_INSTALL_INCLUDEDIR})")
endif()
# Relative paths, so that an installed tree can be moved and `cmake --install --prefix` may name any prefix:
# the executables' RPATH is $ORIGIN/../lib, sonovox.pc finds its prefix from its own folder.
file(RELATIVE_PATH _sonovox_bin_to_lib /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_LIBDIR})
file(RELATIVE_PATH _sonovox_pc_to_prefix /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" _sonovox_pc_to_prefix "${_sonovox_pc_to_prefix}")

# --- headers: the C ABI and the engine's public headers (both under include/sonovox/) ----------------
install(DIRECTORY ${CMAKE_SOURCE_DIR}/plugins/capi/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        COMPONENT development FILES_MATCHING PATTERN "*.h")
install(DIRECTORY ${CMAKE_SOURCE_DIR}/engine/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        COMPONENT development FILES_MATCHING PATTERN "*.h")
# The structs GLSL and C++ share (shaders/*_shared.h), which the engine's layout headers include by bare name:
# under include/sonovox/shared/, on the exported include path and in sonovox.pc's Cflags.
install(DIRECTORY ${CMAKE_SOURCE_DIR}/shaders/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sonovox/shared
        COMPONENT development FILES_MATCHING PATTERN "*_shared.h" PATTERN "shared_begin.h" PATTERN "shared_end.h")

# --- libsonovox: the C ABI, exported as sonovox::sonovox ---------------------------------------------
if(TARGET libsonovox)
  install(TARGETS libsonovox EXPORT sonovoxTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime NAMELINK_COMPONENT development
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} ${CMAKE_INSTALL_INCLUDEDIR}/sonovox/shared)
  install(EXPORT sonovoxTargets NAMESPACE sonovox:: DESTINATION ${SONOVOX_INSTALL_CMAKEDIR}
          COMPONENT development)
  configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/sonovoxConfig.cmake.in
    ${CMAKE_BINARY_DIR}/install/sonovoxConfig.cmake INSTALL_DESTINATION ${SONOVOX_INSTALL_CMAKEDIR}
    PATH_VARS CMAKE_INSTALL_INCLUDEDIR)
  # The soname is libsonovox.so.MAJOR and the header promises every function of the same major version.
  write_basic_package_version_file(${CMAKE_BINARY_DIR}/install/sonovoxConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
  install(FILES ${CMAKE_BINARY_DIR}/install/sonovoxConfig.cmake ${CMAKE_BINARY_DIR}/install/sonovoxConfigVersion.cmake
          DESTINATION ${SONOVOX_INSTALL_CMAKEDIR} COMPONENT development)
  configure_file(${CMAKE_CURRENT_LIST_DIR}/sonovox.pc.in ${CMAKE_BINARY_DIR}/install/sonovox.pc @ONLY)
  install(FILES ${CMAKE_BINARY_DIR}/install/sonovox.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
          COMPONENT development)
endif()

# --- executables: the CLI and the simulator window beside it (`sonovox sim` runs ./sonovox-sim) -------
foreach(_exe sonovox sonovox-sim)
  if(TARGET ${_exe})
    # Linked with it from the start (BUILD_WITH_INSTALL_RPATH): an install RPATH longer than the build one
    # makes CMake pad the build tree's RUNPATH with empty entries, which the loader reads as the current folder.
    set_target_properties(${_exe} PROPERTIES INSTALL_RPATH "$ORIGIN/${_sonovox_bin_to_lib}" BUILD_WITH_INSTALL_RPATH ON)
    install(TARGETS ${_exe} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT cli)
  endif()
endforeach()

# --- CPack: one Debian package with everything above (scripts/package) --------------------------------
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME sonovox)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "sonovox")
set(SONOVOX_PACKAGE_CONTACT "sonovox developers" CACHE STRING "Maintainer field of the .deb")
set(CPACK_PACKAGE_CONTACT "${SONOVOX_PACKAGE_CONTACT}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "B-mode ultrasound simulation of a posable, breathing body (Vulkan)")
set(CPACK_PACKAGE_DESCRIPTION
  "sonovox: a virtual probe over a virtual body, showing the B-mode image of what lies beneath. The sonovox\
 command line, the simulator window, libsonovox (C ABI), its headers, CMake package and pkg-config file.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)            # sonovox_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# dpkg-shlibdeps names the runtime libraries (libvulkan1, libopenvdb10.0, libtbb12, …) so apt installs them;
# the Vulkan loader needs a driver too: lavapipe (mesa-vulkan-drivers) or any other ICD.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "mesa-vulkan-drivers | vulkan-icd")
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)       # shlibs file + ldconfig trigger for libsonovox.so.0
include(CPack)
