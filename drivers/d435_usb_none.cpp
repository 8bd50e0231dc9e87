// SPDX-License-Identifier: MIT
// Stand-in for d435_usb.cpp in builds without libusb: the bulk channel reports Unsupported.
#include "drivers/d435_usb.h"

namespace cuboid {

bool usbHwmAvailable() { return false; }

Result<std::unique_ptr<HwmTransport>> openUsbHwmTransport(const char* /*usbSysfsPath*/, Sys& /*sys*/) {
  return Status::error(Errc::Unsupported, "hwm usb: this build has no libusb (CUBOID_WITH_LIBUSB=OFF or not found); "
                                          "the XU channel is used instead");
}

}  // namespace cuboid
