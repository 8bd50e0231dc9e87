// SPDX-License-Identifier: MIT
// Test paths, from compile definitions set in tests/CMakeLists.txt.
#include "test_paths.h"

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <string>

namespace cuboid::test {

std::string sourceDir() { return CUBOID_TEST_SOURCE_DIR; }

std::string sharedDir() {
  if (const char* env = std::getenv("CUBOID_SHARED_DIR"); env != nullptr && *env != '\0') return env;
  return sourceDir() + "/../shared";
}

std::string realDataDir() {
  const std::string dir = sharedDir() + "/realdata";
  struct stat st {};
  if (::stat((dir + "/README.md").c_str(), &st) != 0) return "";
  return dir;
}

std::string cuboidBinary() { return CUBOID_TEST_BINARY; }

std::string emulatorPrefix() { return CUBOID_TEST_EMULATOR; }

std::string makeTempDir(const std::string& tag) {
  static std::atomic<int> counter{0};
  const std::string base = std::string(CUBOID_TEST_BINARY_DIR) + "/test-tmp";
  ::mkdir(base.c_str(), 0755);
  const std::string dir =
      base + "/" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1));
  std::system(("rm -rf '" + dir + "'").c_str());
  ::mkdir(dir.c_str(), 0755);
  return dir;
}

}  // namespace cuboid::test
