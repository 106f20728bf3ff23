# sonovox_session: the top of the engine — a body, optional rig, pose and breath, the mapping choice with
# the identity at rest, the scanner and skin snapping in one object (ScanSession) that every host drives.
add_library(sonovox_session STATIC scan_session.cpp)
target_include_directories(sonovox_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_link_libraries(sonovox_session PUBLIC sonovox_rig sonovox_ultrasound sonovox_volume sonovox_gpu glm::glm
                                      PRIVATE sonovox_core)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(sonovox_session PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
endif()
