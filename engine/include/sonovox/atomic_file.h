#pragma once
// Nothing half-written: outputs go to a temporary file beside the target and are renamed into place only
// when complete. On any error the temporary is removed and the target is untouched.
#include <cstdio>
#include <functional>
#include <string>

#include "sonovox/result.h"

namespace sonovox {

// Calls write(FILE*) on a temporary file in the target's folder, then fsyncs and renames it to `path`.
Status write_file_atomically(const std::string& path, const std::function<Status(FILE*)>& write);
// Writes a byte string atomically.
Status write_bytes_atomically(const std::string& path, const void* data, size_t size);
// A temporary path beside `path` (same folder, so rename() is atomic); the caller renames or removes it.
std::string temp_path_beside(const std::string& path);
// Renames tmp onto path, or removes tmp and reports why.
Status commit_temp_file(const std::string& tmp, const std::string& path);

}  // namespace sonovox
