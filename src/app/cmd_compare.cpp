// SPDX-License-Identifier: MIT
// cuboid compare: not built yet (issue 8); says so instead of pretending.
#include <cstdio>

#include "app/commands.h"

namespace cuboid::app {

int runCompare(int /*argc*/, char** /*argv*/) {
  std::fprintf(stderr, "cuboid compare: not implemented in this build yet (issue 8)\n");
  return kExitUsage;
}

}  // namespace cuboid::app
