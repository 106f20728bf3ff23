# The engine: one static library per subsystem, public headers in include/sonovox, sources beside.

add_library(sonovox_core STATIC core/result.cpp core/atomic_file.cpp core/host_memory.cpp)
target_include_directories(sonovox_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sonovox_core PUBLIC glm::glm)

# OpenVDB-heavy translation units are kept few (label_volume, vdb_io, nano_grid): they compile slowly.
add_library(sonovox_volume STATIC
  volume/label_volume.cpp
  volume/vdb_io.cpp
  volume/vdb_layout.cpp
  volume/nano_grid.cpp
  volume/png_stack.cpp
  volume/tissue_table.cpp
  volume/phantom.cpp
  volume/phantom_anatomy.cpp
  volume/body.cpp
  volume/slice.cpp)
target_include_directories(sonovox_volume PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sonovox_volume
  PUBLIC sonovox_core glm::glm
  PRIVATE sonovox_assets OpenVDB::openvdb TBB::tbb PNG::PNG ZLIB::ZLIB ${SONOVOX_BLOSC_LIBRARY})
target_include_directories(sonovox_volume PRIVATE ${NANOVDB_INCLUDE_DIR})

# The stages above the volume, in build order (each links only the ones before it; docs/ARCHITECTURE.md).
foreach(stage gpu mesh ultrasound rig session render training)
  add_subdirectory(${stage})
endforeach()
