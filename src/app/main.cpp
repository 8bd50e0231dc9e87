// SPDX-License-Identifier: MIT
// cuboid: entry point; dispatches to the subcommands.
#include <cstdio>
#include <cstring>

#include "app/commands.h"

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* summary;
};

constexpr Command kCommands[] = {
    {"detect", cuboid::app::runDetect, "detect bricks in a recording or a live camera (JSON Lines on stdout)"},
    {"eval", cuboid::app::runEval, "score detections against a recording's truth.jsonl"},
    {"bench", cuboid::app::runBench, "time the detector over a recording held in memory"},
    {"compare", cuboid::app::runCompare, "compare the detector with other approaches on recordings"},
    {"synth", cuboid::app::runSynth, "generate a synthetic recording with ground truth"},
    {"record", cuboid::app::runRecord, "record a D435 to a recording directory"},
    {"info", cuboid::app::runInfo, "list attached cameras, their modes and calibration"},
    {"config", cuboid::app::runConfig, "print the default configuration or check a configuration file"},
};

void printUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: cuboid COMMAND [OPTIONS]\n"
               "\n"
               "Finds coloured foam bricks in RealSense D435 colour + depth frames and reports\n"
               "each brick's top-face centre in 3-D.\n"
               "\n"
               "commands:\n");
  for (const Command& c : kCommands) std::fprintf(out, "  %-8s %s\n", c.name, c.summary);
  std::fprintf(out, "\nRun `cuboid COMMAND --help` for the options of a command.\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    printUsage(argc < 2 ? stderr : stdout);
    return argc < 2 ? cuboid::app::kExitUsage : cuboid::app::kExitOk;
  }
  if (std::strcmp(argv[1], "--version") == 0) {
    std::printf("cuboid %s\n", CUBOID_VERSION);
    return cuboid::app::kExitOk;
  }
  for (const Command& c : kCommands) {
    if (std::strcmp(argv[1], c.name) == 0) return c.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "cuboid: unknown command \"%s\"\n\n", argv[1]);
  printUsage(stderr);
  return cuboid::app::kExitUsage;
}
