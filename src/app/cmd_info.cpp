// SPDX-License-Identifier: MIT
// cuboid info: not built yet (issue 6); says so instead of pretending.
#include <cstdio>

#include "app/commands.h"

namespace cuboid::app {

int runInfo(int /*argc*/, char** /*argv*/) {
  std::fprintf(stderr, "cuboid info: not implemented in this build yet (issue 6)\n");
  return kExitUsage;
}

}  // namespace cuboid::app
