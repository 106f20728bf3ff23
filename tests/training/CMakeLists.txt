add_executable(test_training test_landmarks.cpp test_exercise.cpp)
target_link_libraries(test_training PRIVATE sonovox_training sonovox_volume sonovox_test_common)
catch_discover_tests(test_training DISCOVERY_MODE PRE_TEST TEST_PREFIX "training: "
  PROPERTIES LABELS "training" TIMEOUT 600)
