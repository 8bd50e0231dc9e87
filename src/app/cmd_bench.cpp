// SPDX-License-Identifier: MIT
// cuboid bench: not built yet (issue 5); says so instead of pretending.
#include <cstdio>

#include "app/commands.h"

namespace cuboid::app {

int runBench(int /*argc*/, char** /*argv*/) {
  std::fprintf(stderr, "cuboid bench: not implemented in this build yet (issue 5)\n");
  return kExitUsage;
}

}  // namespace cuboid::app
