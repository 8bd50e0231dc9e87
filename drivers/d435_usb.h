// SPDX-License-Identifier: MIT
// Optional HWM transport over the D435's vendor bulk interface through libusb (D435.md 4.1 B).
#pragma once

#include <memory>

#include "cuboid/status.h"
#include "drivers/d435_hwm.h"
#include "platform/sys.h"

namespace cuboid {

/// True when this build has the libusb transport (CUBOID_WITH_LIBUSB and libusb found).
bool usbHwmAvailable();

/// Opens the bulk HWM channel of the camera whose USB device directory in sysfs is
/// `usbSysfsPath` (busnum/devnum are read from it through `sys`): the first vendor-specific
/// (class 0xFF) interface with a bulk OUT and a bulk IN endpoint, claimed for the lifetime of
/// the transport. Unsupported when the build has no libusb or the device has no such
/// interface (field D435 descriptors show none, D435.md 1: then use XuHwmTransport).
/// Set-up only (allocates); transfer() does not allocate.
Result<std::unique_ptr<HwmTransport>> openUsbHwmTransport(const char* usbSysfsPath, Sys& sys);

}  // namespace cuboid
