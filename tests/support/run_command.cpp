// SPDX-License-Identifier: MIT
// runCuboid: popen with standard error captured through a temporary file.
#include "run_command.h"

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "test_paths.h"

namespace cuboid::test {

std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CommandResult runCuboid(const std::string& args) {
  const std::string errPath = makeTempDir("stderr") + "/stderr.txt";
  const std::string cmd = emulatorPrefix() + shellQuote(cuboidBinary()) + " " + args + " 2>" + shellQuote(errPath);
  CommandResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[65536];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = readFile(errPath);
  return r;
}

std::string withoutTimes(const std::string& text) {
  // Removes every `"ms": <number>, ` (no <regex>: GCC 12 warns inside it under sanitizers).
  static const std::string kKey = "\"ms\": ";
  std::string out;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t at = text.find(kKey, pos);
    if (at == std::string::npos) break;
    std::size_t end = at + kKey.size();
    while (end < text.size() && std::string("-+.0123456789eE").find(text[end]) != std::string::npos) ++end;
    if (text.compare(end, 2, ", ") == 0) end += 2;
    out.append(text, pos, at - pos);
    pos = end;
  }
  out.append(text, pos, std::string::npos);
  return out;
}

}  // namespace cuboid::test
