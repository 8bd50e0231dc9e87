// SPDX-License-Identifier: MIT
// Writes the constructed D435 device description (fixtures/devices/d435) into a directory.
// Usage: make_device_fixture OUTDIR   (see fixtures/devices/README.md)
#include <cstdio>

#include "fake_sys.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_device_fixture OUTDIR\n");
    return 2;
  }
  const cuboid::Status s = cuboid::fake::writeD435Fixture(argv[1]);
  if (!s.isOk()) {
    std::fprintf(stderr, "make_device_fixture: %s\n", s.message());
    return 1;
  }
  return 0;
}
