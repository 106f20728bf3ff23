# Build-time embedding: GLSL compute shaders → SPIR-V headers (glslang's --vn writes a C array),
# and text assets → C++ string headers. Nothing is looked up at run time by relative path.

# sonovox_add_shaders(TARGET <name> SOURCES a.comp b.comp ... [INCLUDES dir...])
# Creates an INTERFACE target whose include path holds `sonovox/shaders/<stem>_<stage>.h`
# with `static const uint32_t k<Stem><Stage>Spv[]`.
function(sonovox_add_shaders)
  cmake_parse_arguments(ARG "" "TARGET" "SOURCES;INCLUDES" ${ARGN})
  set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/generated/sonovox/shaders)
  file(MAKE_DIRECTORY ${out_dir})
  set(headers)
  set(inc_flags)
  foreach(inc ${ARG_INCLUDES})
    list(APPEND inc_flags "-I${inc}")
  endforeach()
  foreach(src ${ARG_SOURCES})
    get_filename_component(abs ${src} ABSOLUTE)
    get_filename_component(stem ${src} NAME_WE)
    get_filename_component(ext ${src} EXT)
    string(SUBSTRING ${ext} 1 -1 stage)
    string(MAKE_C_IDENTIFIER "${stem}_${stage}" cid)
    # CamelCase variable name: k + Stem + Stage + Spv
    string(REPLACE "_" ";" parts "${cid}")
    set(var "k")
    foreach(p ${parts})
      string(SUBSTRING ${p} 0 1 first)
      string(TOUPPER ${first} first)
      string(SUBSTRING ${p} 1 -1 rest)
      string(APPEND var "${first}${rest}")
    endforeach()
    string(APPEND var "Spv")
    set(hdr ${out_dir}/${cid}.h)
    add_custom_command(
      OUTPUT ${hdr}
      COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 --quiet ${inc_flags}
              -I${CMAKE_SOURCE_DIR}/shaders --depfile ${hdr}.d --vn ${var} -o ${hdr} ${abs}
      DEPENDS ${abs} ${CMAKE_SOURCE_DIR}/shaders/sonovox_shared.h
      DEPFILE ${hdr}.d
      COMMENT "glslang ${stem}.${stage} -> ${cid}.h"
      VERBATIM)
    list(APPEND headers ${hdr})
  endforeach()
  add_custom_target(${ARG_TARGET}_gen DEPENDS ${headers})
  add_library(${ARG_TARGET} INTERFACE)
  add_dependencies(${ARG_TARGET} ${ARG_TARGET}_gen)
  target_include_directories(${ARG_TARGET} INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/generated)
endfunction()

# sonovox_embed_text(<out_header> <symbol> <input_file>): a header with
# `inline constexpr std::string_view <symbol> = R"...";` regenerated when the input changes.
function(sonovox_embed_text out_header symbol input)
  add_custom_command(
    OUTPUT ${out_header}
    COMMAND ${CMAKE_COMMAND} -DIN=${input} -DOUT=${out_header} -DSYM=${symbol}
            -P ${CMAKE_SOURCE_DIR}/cmake/EmbedText.cmake
    DEPENDS ${input} ${CMAKE_SOURCE_DIR}/cmake/EmbedText.cmake
    COMMENT "embed ${input}"
    VERBATIM)
endfunction()

