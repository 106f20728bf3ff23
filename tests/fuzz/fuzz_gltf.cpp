// Fuzz target: the glTF rig loader from memory, .glb when the input starts with the binary magic "glTF",
// else JSON .gltf. A loaded rig must pass its own skeleton validation.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "sonovox/rig/gltf_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sonovox;
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  auto rig = load_rig_from_memory(std::span<const uint8_t>(data, size), glb, glb ? "fuzz.glb" : "fuzz.gltf");
  if (rig.ok()) {
    if (!rig->skeleton.validate().ok()) std::abort();  // the loader promises a valid skeleton
    (void)rig->skeleton.rest_world();
  }
  return 0;
}
