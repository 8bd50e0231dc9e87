// SPDX-License-Identifier: MIT
// The subcommands of the `cuboid` executable. Each returns the process exit code:
// 0 ok, 1 bad input that stopped the run, 2 usage error.
#pragma once

namespace cuboid::app {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 1;
constexpr int kExitUsage = 2;

// argv[0] is the subcommand name; the options follow.
int runDetect(int argc, char** argv);
int runEval(int argc, char** argv);
int runBench(int argc, char** argv);
int runSynth(int argc, char** argv);
int runInfo(int argc, char** argv);
int runRecord(int argc, char** argv);
int runCompare(int argc, char** argv);
int runConfig(int argc, char** argv);

}  // namespace cuboid::app
