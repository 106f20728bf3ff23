#pragma once
// Helpers shared by the fuzz targets: a per-process scratch folder on tmpfs and a byte-string splitter.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace sonovox::fuzz {

// /dev/shm/sonovox-fuzz-<pid> (tmpfs: no disk traffic), else the system temp folder.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                     ? std::filesystem::path("/dev/shm")
                                     : std::filesystem::temp_directory_path();
    std::filesystem::path d = base / ("sonovox-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d, ec);
    return d;
  }();
  return dir;
}

inline void write_file(const std::filesystem::path& path, const uint8_t* data, size_t size) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
}

// Splits `data` at every occurrence of `sep` (the seeds join their parts with it).
inline std::vector<std::string_view> split(const uint8_t* data, size_t size, std::string_view sep) {
  std::string_view s(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> parts;
  size_t at = 0;
  for (;;) {
    const size_t next = s.find(sep, at);
    if (next == std::string_view::npos) {
      parts.push_back(s.substr(at));
      return parts;
    }
    parts.push_back(s.substr(at, next - at));
    at = next + sep.size();
  }
}

}  // namespace sonovox::fuzz
