# sonovox_training: what turns images into exercises. Landmarks from the labels (tissue shapes, their
# connected pieces, interfaces between tissues) that target planes are built from.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(sonovox_training STATIC landmarks.cpp)
target_include_directories(sonovox_training PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_link_libraries(sonovox_training PUBLIC sonovox_volume glm::glm PRIVATE Eigen3::Eigen TBB::tbb)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(sonovox_training PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
endif()
