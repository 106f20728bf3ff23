// host_memory_available, format_gib (sonovox/host_memory.h).
#include "sonovox/host_memory.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>

namespace sonovox {

uint64_t host_memory_available() {
  uint64_t avail = 0;
  if (FILE* f = std::fopen("/proc/meminfo", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f)) {
      unsigned long long kb = 0;
      if (std::sscanf(line, "MemAvailable: %llu kB", &kb) == 1) {
        avail = uint64_t(kb) * 1024;
        break;
      }
    }
    std::fclose(f);
  }
  if (avail == 0) {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    if (pages > 0 && page > 0) avail = uint64_t(pages) * uint64_t(page);
  }
  rlimit lim{};
  if (getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY && uint64_t(lim.rlim_cur) < avail) {
    avail = uint64_t(lim.rlim_cur);
  }
  return avail == 0 ? UINT64_MAX : avail;
}

std::string format_gib(uint64_t bytes) {
  char out[32];
  std::snprintf(out, sizeof out, "%.1f GiB", double(bytes) / double(1ull << 30));
  return out;
}

}  // namespace sonovox
