#pragma once
// Runs a shell command and captures its stdout (stderr too with " 2>&1" in the command).
#include <cstdio>
#include <string>
#include <sys/wait.h>

#include <catch2/catch_test_macros.hpp>

namespace sonovox::test {

struct CommandResult {
  int exit_code = -1;
  std::string out;
};

inline CommandResult run_command(const std::string& cmd) {
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline std::string cli() { return SONOVOX_CLI; }

}  // namespace sonovox::test
