// SPDX-License-Identifier: MIT
// Test helper: run a command line, capture stdout, stderr and the exit code.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace cuboid::test {

struct CommandOutput {
  int exitCode = -1;
  std::string out, err;
};

/// Runs `command` through the shell; stderr goes to `errPath` and is read back.
inline CommandOutput runCommand(const std::string& command, const std::string& errPath) {
  CommandOutput r;
  std::FILE* p = ::popen((command + " 2>'" + errPath + "'").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream f(errPath);
  std::stringstream ss;
  ss << f.rdbuf();
  r.err = ss.str();
  return r;
}

}  // namespace cuboid::test
