// SPDX-License-Identifier: MIT
// Runs the cuboid executable (under the cross emulator when there is one) for e2e tests.
#pragma once

#include <string>

namespace cuboid::test {

struct CommandResult {
  int exitCode = -1;  ///< the process's exit status, or -1 if it did not exit normally
  std::string out;    ///< standard output
  std::string err;    ///< standard error
};

/// Runs `cuboid ARGS` (ARGS is shell text, quote paths yourself) and captures both streams.
CommandResult runCuboid(const std::string& args);

/// Single-quotes `s` for a POSIX shell.
std::string shellQuote(const std::string& s);

/// Reads a whole file ("" if missing).
std::string readFile(const std::string& path);

/// `text` with every `"ms": <number>` field removed, for comparing runs of the detector.
std::string withoutTimes(const std::string& text);

}  // namespace cuboid::test
