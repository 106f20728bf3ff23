#pragma once
// How much host memory an allocation may take: what the OS reports as available (Linux MemAvailable),
// capped by this process's address-space limit. Loaders compare what a file or a size asks for with it and
// refuse (ErrorCode::OutOfMemory) before allocating, instead of dying in std::bad_alloc or the OOM killer.
#include <cstdint>
#include <string>

namespace sonovox {

// Bytes; UINT64_MAX when nothing can be read.
uint64_t host_memory_available();
// "12.3 GiB", for messages.
std::string format_gib(uint64_t bytes);

}  // namespace sonovox
