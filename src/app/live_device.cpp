// SPDX-License-Identifier: MIT
// LiveDevice: the real OS or the fake D435 (test hook), for the camera commands.
#include "app/live_device.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "fake_sys.h"

namespace cuboid::app {

LiveDevice::LiveDevice() : sys_(&posixSys()) {}
LiveDevice::~LiveDevice() = default;

Status LiveDevice::init(const char* fakeDir) {
  const char* dir = fakeDir;
  if (dir == nullptr) {
    const char* env = std::getenv("CUBOID_FAKE_DEVICE");
    if (env != nullptr && *env != '\0') dir = env;
  }
  if (dir == nullptr) return Status::ok();
  auto fake = std::make_unique<fake::FakeSys>();
  Status s = fake->loadDirectory(dir);
  if (!s.isOk()) return s;
  const char* usb2 = std::getenv("CUBOID_FAKE_USB2");
  if (usb2 != nullptr && std::strcmp(usb2, "1") == 0) fake->setUsb2(true);
  std::fprintf(stderr, "cuboid: using the FAKE D435 from %s (test hook)\n", dir);
  sys_ = fake.get();
  fake_ = std::move(fake);
  return Status::ok();
}

bool parseModeArg(const char* text, V4l2Mode& mode) {
  int w = 0, h = 0, fps = 0;
  char tail = 0;
  if (std::sscanf(text, "%dx%d@%d%c", &w, &h, &fps, &tail) != 3) return false;
  if (w <= 0 || h <= 0 || fps <= 0 || w > 4096 || h > 4096 || fps > 1000) return false;
  mode.width = w;
  mode.height = h;
  mode.fps = fps;
  return true;
}

}  // namespace cuboid::app
