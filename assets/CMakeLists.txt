# Assets compiled into the binary (no run-time lookup by relative path).
set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated/sonovox/embedded)
file(MAKE_DIRECTORY ${gen})
sonovox_embed_text(${gen}/tissues_tsv.h tissues_tsv ${CMAKE_CURRENT_SOURCE_DIR}/tissues.tsv)
add_custom_target(sonovox_assets_gen DEPENDS ${gen}/tissues_tsv.h)
add_library(sonovox_assets INTERFACE)
add_dependencies(sonovox_assets sonovox_assets_gen)
target_include_directories(sonovox_assets INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/generated)
