// SPDX-License-Identifier: MIT
// cuboid synth: not built yet (issue 2); says so instead of pretending.
#include <cstdio>

#include "app/commands.h"

namespace cuboid::app {

int runSynth(int /*argc*/, char** /*argv*/) {
  std::fprintf(stderr, "cuboid synth: not implemented in this build yet (issue 2)\n");
  return kExitUsage;
}

}  // namespace cuboid::app
