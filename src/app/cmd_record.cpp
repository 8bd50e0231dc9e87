// SPDX-License-Identifier: MIT
// cuboid record: not built yet (issue 6); says so instead of pretending.
#include <cstdio>

#include "app/commands.h"

namespace cuboid::app {

int runRecord(int /*argc*/, char** /*argv*/) {
  std::fprintf(stderr, "cuboid record: not implemented in this build yet (issue 6)\n");
  return kExitUsage;
}

}  // namespace cuboid::app
