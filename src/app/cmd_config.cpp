// SPDX-License-Identifier: MIT
// cuboid config: print the default configuration, or check a configuration file.
#include <cstdio>
#include <cstring>

#include "app/commands.h"
#include "app/common.h"
#include "io/config_json.h"

namespace cuboid::app {

namespace {
constexpr const char* kUsage =
    "usage: cuboid config [--defaults | --check FILE | --show FILE]\n"
    "\n"
    "  --defaults     print the built-in configuration as a complete file (the default;\n"
    "                 docs/default-config.json is exactly this; docs/CONFIG.md explains it)\n"
    "  --check FILE   read FILE; exit 0 if it is valid, else 1 with a message naming the key\n"
    "  --show FILE    print FILE as the detector sees it: every key, defaults filled in\n";
}  // namespace

int runConfig(int argc, char** argv) {
  if (argc <= 1 || (argc == 2 && std::strcmp(argv[1], "--defaults") == 0)) {
    std::fputs(io::writeConfigJson(Config::defaults()).c_str(), stdout);
    return kExitOk;
  }
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }
  if (argc == 3 && (std::strcmp(argv[1], "--check") == 0 || std::strcmp(argv[1], "--show") == 0)) {
    Result<Config> c = loadConfig(argv[2]);
    if (!c.isOk()) {
      std::fprintf(stderr, "cuboid config: %s\n", c.status().message());
      return kExitBadInput;
    }
    if (argv[1][2] == 's') {
      std::fputs(io::writeConfigJson(c.value()).c_str(), stdout);
    } else {
      std::fprintf(stderr, "cuboid config: %s is valid\n", argv[2]);
    }
    return kExitOk;
  }
  std::fprintf(stderr, "cuboid config: unexpected arguments\n\n%s", kUsage);
  return kExitUsage;
}

}  // namespace cuboid::app
