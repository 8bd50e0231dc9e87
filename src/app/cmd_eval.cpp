// SPDX-License-Identifier: MIT
// cuboid eval: not built yet (issue 5); says so instead of pretending.
#include <cstdio>

#include "app/commands.h"

namespace cuboid::app {

int runEval(int /*argc*/, char** /*argv*/) {
  std::fprintf(stderr, "cuboid eval: not implemented in this build yet (issue 5)\n");
  return kExitUsage;
}

}  // namespace cuboid::app
