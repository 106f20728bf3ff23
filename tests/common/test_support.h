#pragma once
// Test helpers: the shared data folder (../shared beside the checkout), scratch folders, tiny PNG stacks.
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include <catch2/catch_test_macros.hpp>

namespace sonovox::test {

// ../shared beside the checkout, or $SONOVOX_SHARED. Empty when absent.
inline std::string shared_dir() {
  if (const char* env = std::getenv("SONOVOX_SHARED")) return env;
  std::error_code ec;
  if (std::filesystem::is_directory(SONOVOX_SHARED_DIR "/austinman", ec)) return SONOVOX_SHARED_DIR;
  return {};
}

inline bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

// The AustinMan folder of one resolution ("1mm", "2mm", "8mm"). A test that needs it and cannot find it
// fails in CI (CI=true) and skips with a visible message elsewhere.
#define SVX_REQUIRE_AUSTINMAN(var, res)                                                          \
  const std::string var = ::sonovox::test::shared_dir().empty()                                 \
                              ? std::string()                                                   \
                              : ::sonovox::test::shared_dir() + "/austinman/" res;              \
  if (var.empty() || !std::filesystem::is_directory(var)) {                                     \
    if (::sonovox::test::in_ci()) FAIL("CI=true but ../shared/austinman/" res " is missing");   \
    SKIP("../shared/austinman/" res " not found (set SONOVOX_SHARED): skipping real-data test"); \
  }

// A fresh, empty folder under the build tree, removed at scope exit.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name) {
    // The process id keeps test cases that ctest runs in parallel (one process each) out of each other's way.
    path_ = std::filesystem::path(SONOVOX_BUILD_DIR) / "test-scratch" / (name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string str() const { return path_.string(); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  // Every entry of the folder (to check that nothing half-written was left).
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (auto& e : std::filesystem::directory_iterator(path_)) out.push_back(e.path().filename().string());
    return out;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace sonovox::test
