# Engine compute shaders, compiled to SPIR-V and embedded (see cmake/SonovoxEmbed.cmake): link
# `sonovox_shaders` and include "sonovox/shaders/<stem>_comp.h" for `k<Stem>CompSpv`.
# Test-only kernels (test_fill.comp, test_saxpy.comp) live here too, but are registered by
# tests/gpu/CMakeLists.txt as `sonovox_gpu_test_shaders`.
set(SONOVOX_ENGINE_SHADERS)
foreach(shader nano_sample.comp nano_sample_bda.comp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${shader})
    list(APPEND SONOVOX_ENGINE_SHADERS ${CMAKE_CURRENT_SOURCE_DIR}/${shader})
  endif()
endforeach()
# PNanoVDB.h (nano_labels.glsl) comes from the NanoVDB headers.
set(SONOVOX_SHADER_INCLUDES)
if(NANOVDB_INCLUDE_DIR)
  list(APPEND SONOVOX_SHADER_INCLUDES ${NANOVDB_INCLUDE_DIR})
endif()
sonovox_add_shaders(TARGET sonovox_shaders SOURCES ${SONOVOX_ENGINE_SHADERS} INCLUDES ${SONOVOX_SHADER_INCLUDES})
