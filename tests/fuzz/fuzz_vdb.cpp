// Fuzz target: the .vdb reader (read_vdb) on fuzzed file contents written to tmpfs.
#include <cstdint>
#include <cstdlib>

#include "fuzz_util.h"
#include "sonovox/volume/vdb_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sonovox;
  const auto path = fuzz::scratch_dir() / "fuzz.vdb";
  fuzz::write_file(path, data, size);
  auto v = read_vdb(path.string());
  if (v.ok()) {
    (void)v->active_bbox();
    (void)v->label_histogram();
    (void)v->label_at({0, 0, 0});
  } else if (v.error().message.find("fuzz.vdb") == std::string::npos) {
    std::abort();  // errors name the file
  }
  return 0;
}
