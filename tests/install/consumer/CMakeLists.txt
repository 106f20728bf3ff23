# A host project outside sonovox's build: it knows only the installed package (tests/install/install_test.sh
# configures it with CMAKE_PREFIX_PATH=<prefix>). The pkg-config build compiles the same consumer.c by hand.
cmake_minimum_required(VERSION 3.16)
project(sonovox_consumer LANGUAGES C)

# SONOVOX_CONSUMER_WANTS: a version to ask for (the driver asks for the next major too, which must fail).
find_package(sonovox ${SONOVOX_CONSUMER_WANTS} CONFIG REQUIRED)
add_executable(consumer consumer.c)
set_target_properties(consumer PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(consumer PRIVATE -pedantic -Werror -Wall -Wextra)
target_compile_definitions(consumer PRIVATE SONOVOX_EXPECTED_VERSION="${sonovox_VERSION}")
target_link_libraries(consumer PRIVATE sonovox::sonovox)
