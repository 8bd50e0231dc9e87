// SPDX-License-Identifier: MIT
// cuboid detect: not built yet (issue 5); says so instead of pretending.
#include <cstdio>

#include "app/commands.h"

namespace cuboid::app {

int runDetect(int /*argc*/, char** /*argv*/) {
  std::fprintf(stderr, "cuboid detect: not implemented in this build yet (issue 5)\n");
  return kExitUsage;
}

}  // namespace cuboid::app
