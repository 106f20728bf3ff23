# sonovox_ultrasound: the ultrasound pass (probe geometry, GPU image formation, scan conversion).
get_filename_component(SONOVOX_US_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
file(GLOB SONOVOX_US_SHADERS CONFIGURE_DEPENDS ${SONOVOX_US_ROOT}/shaders/us_*.comp)
sonovox_add_shaders(TARGET sonovox_ultrasound_shaders SOURCES ${SONOVOX_US_SHADERS} INCLUDES ${NANOVDB_INCLUDE_DIR})

add_library(sonovox_ultrasound STATIC
  probe.cpp
  params.cpp
  scanner.cpp
  mapping.cpp
  frame_io.cpp)
target_include_directories(sonovox_ultrasound
  PUBLIC ${SONOVOX_US_ROOT}/engine/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sonovox_ultrasound
  PUBLIC sonovox_gpu sonovox_volume glm::glm
  PRIVATE sonovox_ultrasound_shaders sonovox_core)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(sonovox_ultrasound PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
endif()
