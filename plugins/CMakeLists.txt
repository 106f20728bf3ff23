# Hosts of the engine: the CLI, the C ABI, the simulator window and the Python package.
foreach(sub cli capi sim python)
  add_subdirectory(${sub})
endforeach()
