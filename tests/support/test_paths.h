// SPDX-License-Identifier: MIT
// Where tests find the source tree, ../shared and the cuboid executable.
#pragma once

#include <string>

namespace cuboid::test {

/// The project's source directory (compiled in).
std::string sourceDir();
/// ../shared beside the source tree, or $CUBOID_SHARED_DIR when set.
std::string sharedDir();
/// ../shared/realdata, or "" when it is absent (tests that need it say so and fail/skip
/// as their own rules demand).
std::string realDataDir();
/// Path of the built `cuboid` executable (compiled in).
std::string cuboidBinary();
/// The command prefix that runs target binaries: "" on the host, the emulator when cross
/// compiling (e.g. "qemu-aarch64 -L /usr/aarch64-linux-gnu ").
std::string emulatorPrefix();
/// A fresh empty directory under the build tree's temp area, unique per call.
std::string makeTempDir(const std::string& tag);

}  // namespace cuboid::test

#include <cstdlib>
#include <gtest/gtest.h>

namespace cuboid::test {
/// True when missing real data must fail the test rather than skip it (CI=true or
/// CUBOID_REQUIRE_REALDATA=1).
inline bool realDataRequired() {
  const char* ci = std::getenv("CI");
  const char* req = std::getenv("CUBOID_REQUIRE_REALDATA");
  return (ci != nullptr && std::string(ci) == "true") || (req != nullptr && std::string(req) == "1");
}
}  // namespace cuboid::test

/// Declares `std::string var` = the realdata directory, or ends the test: a skip saying
/// plainly that the data is absent and where it was looked for, or a failure in CI.
#define CUBOID_REALDATA_DIR_OR_SKIP(var)                                                           \
  const std::string var = ::cuboid::test::realDataDir();                                           \
  if (var.empty()) {                                                                               \
    if (::cuboid::test::realDataRequired())                                                        \
      FAIL() << "realdata not found at " << ::cuboid::test::sharedDir() << "/realdata (required)"; \
    GTEST_SKIP() << "realdata not found at " << ::cuboid::test::sharedDir() << "/realdata";        \
  }
