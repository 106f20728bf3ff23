# sonovox_training: what turns images into exercises. Landmarks from the labels (tissue shapes, their
# connected pieces, interfaces between tissues), exercise files (assets/exercises) and their target planes,
# and the score of a probe placement against them.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(sonovox_training STATIC landmarks.cpp exercise_spec.cpp exercise_target.cpp exercise_hints.cpp)
target_include_directories(sonovox_training PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_link_libraries(sonovox_training PUBLIC sonovox_volume sonovox_ultrasound glm::glm
  PRIVATE sonovox_assets Eigen3::Eigen TBB::tbb nlohmann_json::nlohmann_json)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(sonovox_training PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
endif()
