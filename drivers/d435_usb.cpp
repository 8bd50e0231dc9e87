// SPDX-License-Identifier: MIT
// libusb bulk HWM transport (compiled only with libusb; d435_usb_none.cpp otherwise).
#include "drivers/d435_usb.h"

#include <libusb.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace cuboid {
namespace {

// 5000 ms is librealsense's default HWM timeout (D435.md 4.1 B).
constexpr unsigned kTimeoutMs = 5000;

// The bulk channel carries the same packets as the XU (D435.md 4.1 B), without the 1024-byte
// padding and the length word at 1020: the reply is as long as the device makes it.
// Not through Sys: libusb makes its own syscalls; tests use the HwmTransport interface.
class UsbHwmTransport final : public HwmTransport {
public:
  UsbHwmTransport(libusb_context* ctx, libusb_device_handle* h, int iface, unsigned char out, unsigned char in)
      : ctx_(ctx), h_(h), iface_(iface), out_(out), in_(in) {}
  ~UsbHwmTransport() override {
    libusb_release_interface(h_, iface_);
    libusb_close(h_);
    libusb_exit(ctx_);
  }
  UsbHwmTransport(const UsbHwmTransport&) = delete;
  UsbHwmTransport& operator=(const UsbHwmTransport&) = delete;

  Result<std::size_t> transfer(ByteSpan request, MutableByteSpan reply) override {
    // Step 1: write the packet as is; step 2: read up to 1024 bytes of reply.
    int done = 0;
    int r = libusb_bulk_transfer(h_, out_, const_cast<unsigned char*>(request.data()), static_cast<int>(request.size()),
                                 &done, kTimeoutMs);
    if (r != 0 || done != static_cast<int>(request.size()))
      return Status::error(r == LIBUSB_ERROR_NO_DEVICE ? Errc::DeviceLost : Errc::Io,
                           "hwm usb: bulk OUT 0x%02x: %s (%d of %zu bytes)", out_, libusb_error_name(r), done,
                           request.size());
    // Replies never exceed the 1024-byte HWM buffer (lrs: src/hw-monitor.h).
    const int want = static_cast<int>(reply.size() < kHwmBufferSize ? reply.size() : kHwmBufferSize);
    r = libusb_bulk_transfer(h_, in_, reply.data(), want, &done, kTimeoutMs);
    if (r != 0)
      return Status::error(r == LIBUSB_ERROR_NO_DEVICE ? Errc::DeviceLost : (r == LIBUSB_ERROR_TIMEOUT ? Errc::Timeout : Errc::Io),
                           "hwm usb: bulk IN 0x%02x: %s", in_, libusb_error_name(r));
    return static_cast<std::size_t>(done);
  }
  const char* name() const override { return "usb-bulk"; }

private:
  libusb_context* ctx_;
  libusb_device_handle* h_;
  int iface_;
  unsigned char out_, in_;
};

// busnum/devnum identify the device libusb sees; they change on every re-enumeration, so
// they are read fresh from sysfs at each open.
int readInt(Sys& sys, const char* dir, const char* name) {
  char path[300];
  std::snprintf(path, sizeof path, "%s/%s", dir, name);
  char buf[32] = {};
  const std::int64_t n = readWholeFile(sys, path, buf, sizeof buf - 1);
  if (n <= 0) return -1;
  return std::atoi(buf);
}

}  // namespace

bool usbHwmAvailable() { return true; }

Result<std::unique_ptr<HwmTransport>> openUsbHwmTransport(const char* usbSysfsPath, Sys& sys) {
  // Step 1: bus and address from sysfs, so we open exactly the camera discovery found.
  const int bus = readInt(sys, usbSysfsPath, "busnum");
  const int addr = readInt(sys, usbSysfsPath, "devnum");
  if (bus < 0 || addr < 0)
    return Status::error(Errc::NotFound, "hwm usb: no busnum/devnum under %s", usbSysfsPath);
  libusb_context* ctx = nullptr;
  if (libusb_init(&ctx) != 0) return Status::error(Errc::Io, "hwm usb: libusb_init failed");
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  libusb_device* found = nullptr;
  for (ssize_t i = 0; i < n; ++i)
    if (libusb_get_bus_number(list[i]) == bus && libusb_get_device_address(list[i]) == addr) found = list[i];
  // Step 2: a vendor-specific interface with one bulk OUT and one bulk IN endpoint.
  int iface = -1;
  unsigned char epOut = 0, epIn = 0;
  if (found != nullptr) {
    libusb_config_descriptor* cfg = nullptr;
    if (libusb_get_active_config_descriptor(found, &cfg) == 0) {
      for (int i = 0; i < cfg->bNumInterfaces && iface < 0; ++i) {
        for (int a = 0; a < cfg->interface[i].num_altsetting && iface < 0; ++a) {
          const libusb_interface_descriptor& d = cfg->interface[i].altsetting[a];
          if (d.bInterfaceClass != LIBUSB_CLASS_VENDOR_SPEC) continue;
          unsigned char o = 0, in = 0;
          for (int e = 0; e < d.bNumEndpoints; ++e) {
            const libusb_endpoint_descriptor& ep = d.endpoint[e];
            if ((ep.bmAttributes & 0x3) != LIBUSB_TRANSFER_TYPE_BULK) continue;
            if ((ep.bEndpointAddress & LIBUSB_ENDPOINT_IN) != 0) {
              if (in == 0) in = ep.bEndpointAddress;
            } else if (o == 0) {
              o = ep.bEndpointAddress;
            }
          }
          if (o != 0 && in != 0) {
            iface = d.bInterfaceNumber;
            epOut = o;
            epIn = in;
          }
        }
      }
      libusb_free_config_descriptor(cfg);
    }
  }
  // Step 3: open and claim. Claiming a vendor interface does not touch uvcvideo's interfaces
  // 0-4, so streaming continues (an XU class request over libusb would not, D435.md 4.1).
  libusb_device_handle* h = nullptr;
  int r = LIBUSB_ERROR_NOT_FOUND;
  if (found != nullptr && iface >= 0) r = libusb_open(found, &h);
  libusb_free_device_list(list, 1);
  if (found == nullptr) {
    libusb_exit(ctx);
    return Status::error(Errc::NotFound, "hwm usb: no USB device at bus %d address %d", bus, addr);
  }
  if (iface < 0) {
    libusb_exit(ctx);
    return Status::error(Errc::Unsupported, "hwm usb: device %d-%d has no vendor bulk interface (use the XU channel)",
                         bus, addr);
  }
  if (r != 0) {
    libusb_exit(ctx);
    return Status::error(Errc::Io, "hwm usb: open %d-%d: %s", bus, addr, libusb_error_name(r));
  }
  r = libusb_claim_interface(h, iface);
  if (r != 0) {
    libusb_close(h);
    libusb_exit(ctx);
    return Status::error(r == LIBUSB_ERROR_BUSY ? Errc::Busy : Errc::Io, "hwm usb: claim interface %d: %s", iface,
                         libusb_error_name(r));
  }
  return std::unique_ptr<HwmTransport>(new UsbHwmTransport(ctx, h, iface, epOut, epIn));
}

}  // namespace cuboid
