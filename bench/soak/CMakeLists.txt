# Soak: many simulate calls on the phantom with random placements, poses and breathing (bench/soak/soak.cpp).
# `soak` is run by hand for the long figures (docs/RELIABILITY.md); a short run is a ctest labelled "soak".
add_executable(soak soak.cpp vk_census.cpp)
target_include_directories(soak PRIVATE ${CMAKE_SOURCE_DIR}/engine)
target_link_libraries(soak PRIVATE sonovox_session sonovox_rig sonovox_ultrasound sonovox_gpu nlohmann_json::nlohmann_json
                                   Vulkan::Vulkan ${CMAKE_DL_LIBS})
if(SONOVOX_BUILD_TESTS)
  set(_soak_args --calls 150 --warmup 50)
  if(SONOVOX_SANITIZE)
    list(APPEND _soak_args --no-rss-check)  # ASan's quarantine holds freed memory; LeakSanitizer checks leaks
  endif()
  add_test(NAME "soak: 150 simulate calls, no NaN, no validation message, no leak" COMMAND soak ${_soak_args})
  set_tests_properties("soak: 150 simulate calls, no NaN, no validation message, no leak"
    PROPERTIES LABELS "soak;gpu" TIMEOUT 900)
endif()
