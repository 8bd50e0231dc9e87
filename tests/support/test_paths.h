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
