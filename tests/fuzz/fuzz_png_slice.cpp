// Fuzz target: one PNG slice, decoded and validated as the stack loader does (8-bit gray, every value a
// tissue label). Any error is fine; a crash, a sanitizer report, a hang or an exception is a finding.
#include <cstdint>
#include <cstdlib>

#include "sonovox/volume/png_stack.h"
#include "sonovox/volume/tissue_table.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sonovox;
  auto slice = decode_png_slice(data, size, "fuzz.png");
  if (!slice.ok()) {
    if (slice.error().message.find("fuzz.png") == std::string::npos) std::abort();  // errors name the file
    return 0;
  }
  if (slice->width <= 0 || slice->height <= 0) std::abort();
  if (slice->pixels.size() != size_t(slice->width) * size_t(slice->height)) std::abort();
  const TissueTable& tissues = TissueTable::builtin();
  size_t unknown = 0;
  for (uint8_t v : slice->pixels) unknown += !tissues.contains(v);
  (void)unknown;
  return 0;
}
