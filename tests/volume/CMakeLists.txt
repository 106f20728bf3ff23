add_executable(test_volume
  test_png_stack.cpp
  test_label_volume.cpp
  test_vdb_io.cpp
  test_austinman.cpp
  test_tissue_table.cpp
  test_phantom.cpp)
target_link_libraries(test_volume PRIVATE sonovox_volume sonovox_test_common OpenVDB::openvdb TBB::tbb)
target_include_directories(test_volume PRIVATE ${NANOVDB_INCLUDE_DIR})
add_dependencies(test_volume sonovox)
catch_discover_tests(test_volume DISCOVERY_MODE PRE_TEST TEST_PREFIX "volume: ")
