#include "sonovox/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace sonovox {

std::string temp_path_beside(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

Status commit_temp_file(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    return fail(ErrorCode::Io, path, ": cannot move the finished file into place: ", std::strerror(e));
  }
  return ok_status();
}

Status write_file_atomically(const std::string& path, const std::function<Status(FILE*)>& write) {
  const std::string tmp = temp_path_beside(path);
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) {
    return fail(ErrorCode::Io, path, ": cannot create output file: ", std::strerror(errno));
  }
  Status st = write(f);
  if (st && (std::fflush(f) != 0 || ::fsync(::fileno(f)) != 0)) {
    st = fail(ErrorCode::Io, path, ": write failed: ", std::strerror(errno));
  }
  if (std::fclose(f) != 0 && st) st = fail(ErrorCode::Io, path, ": close failed: ", std::strerror(errno));
  if (!st) {
    std::remove(tmp.c_str());
    return st;
  }
  return commit_temp_file(tmp, path);
}

Status write_bytes_atomically(const std::string& path, const void* data, size_t size) {
  return write_file_atomically(path, [&](FILE* f) -> Status {
    if (size && std::fwrite(data, 1, size, f) != size) {
      return fail(ErrorCode::Io, path, ": write failed: ", std::strerror(errno));
    }
    return ok_status();
  });
}

}  // namespace sonovox
