# libsonovox.so: the stable C ABI over the engine's public C++ API (include/sonovox/sonovox.h).
# Only svx_* symbols are exported: -fvisibility=hidden for our sources and a version script for
# everything linked in statically (the engine libraries are built with -fPIC: CMAKE_POSITION_INDEPENDENT_CODE).
get_filename_component(SONOVOX_CAPI_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

add_library(libsonovox SHARED capi_context.cpp capi_body.cpp capi_rig.cpp capi_scan.cpp)
set_target_properties(libsonovox PROPERTIES
  OUTPUT_NAME sonovox
  C_VISIBILITY_PRESET hidden
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sonovox.map)
# Installed: soname libsonovox.so.MAJOR, exported as sonovox::sonovox (cmake/SonovoxInstall.cmake). A wheel's
# private copy (scikit-build-core, SKBUILD) is one plain libsonovox.so loaded by path.
if(NOT SKBUILD)
  set_target_properties(libsonovox PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
endif()
set_target_properties(libsonovox PROPERTIES EXPORT_NAME sonovox)
add_library(sonovox::sonovox ALIAS libsonovox)
target_include_directories(libsonovox PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${SONOVOX_CAPI_ROOT}/engine/include)
target_compile_definitions(libsonovox PRIVATE SONOVOX_CAPI_BUILD
  SONOVOX_VERSION_MAJOR=${PROJECT_VERSION_MAJOR} SONOVOX_VERSION_MINOR=${PROJECT_VERSION_MINOR}
  SONOVOX_VERSION_PATCH=${PROJECT_VERSION_PATCH} SONOVOX_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(libsonovox PRIVATE sonovox_ultrasound sonovox_mesh sonovox_volume sonovox_gpu sonovox_core
                                         glm::glm Vulkan::Vulkan)
target_link_options(libsonovox PRIVATE
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/sonovox.map -Wl,--no-undefined -Wl,--exclude-libs,ALL)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(libsonovox PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
endif()

# Poses, breathing and the posed -> rest mapping through the engine's scan session (capi_rig.cpp).
target_link_libraries(libsonovox PRIVATE sonovox_session sonovox_rig)
