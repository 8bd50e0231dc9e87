// SPDX-License-Identifier: MIT
// Shared by the commands that talk to a camera (info, record, detect --device): which Sys
// to use (the real OS, or the fake D435 test hook) and the live-mode options.
#pragma once

#include <memory>

#include "cuboid/status.h"
#include "drivers/d435_source.h"
#include "platform/sys.h"

namespace cuboid::app {

/// The OS seam a live command uses. Normally posixSys(). TEST HOOK: when `--fake-device DIR`
/// is given (or the environment has CUBOID_FAKE_DEVICE=DIR) it is a FakeSys built from DIR
/// (e.g. fixtures/devices/d435), so the commands run without a camera; CUBOID_FAKE_USB2=1
/// puts that fake on a USB 2 link. Not for production use.
class LiveDevice {
public:
  LiveDevice();
  ~LiveDevice();
  /// `fakeDir` from the command line, or nullptr (then the environment decides).
  Status init(const char* fakeDir);
  Sys& sys() { return *sys_; }
  bool isFake() const { return fake_ != nullptr; }

private:
  std::unique_ptr<Sys> fake_;
  Sys* sys_;
};

/// Parses "WxH@FPS" (e.g. "848x480@30") into `mode` (fourcc kept). False on bad syntax.
bool parseModeArg(const char* text, V4l2Mode& mode);

}  // namespace cuboid::app
