add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE sonovox_volume sonovox_test_common nlohmann_json::nlohmann_json)
add_dependencies(test_cli sonovox)
catch_discover_tests(test_cli DISCOVERY_MODE PRE_TEST TEST_PREFIX "cli: ")
