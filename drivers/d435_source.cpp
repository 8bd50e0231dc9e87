// SPDX-License-Identifier: MIT
// D435Source: discovery -> HWM calibration -> two V4L2 streams -> timestamp pairing, with
// drop accounting, time-outs and reconnection after an unplug.
#include "drivers/d435_source.h"

#include <linux/videodev2.h>
#include <poll.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "drivers/d435_usb.h"

namespace cuboid {
namespace {

// Stream index 0 is depth, 1 is colour, everywhere in this file (dev_, fmt_, held_).
const char* streamName(int s) { return s == 0 ? "depth" : "colour"; }

void modeText(const V4l2Mode& m, char out[40]) {
  char f[5];
  fourccName(m.fourcc, f);
  std::snprintf(out, 40, "%dx%d %s @%d", m.width, m.height, f, m.fps);
}

template <std::size_t N>
void copyStr(char (&dst)[N], const char* src) {
  std::size_t n = 0;
  while (n + 1 < N && src[n] != '\0') {
    dst[n] = src[n];
    ++n;
  }
  dst[n] = '\0';
}

}  // namespace

// Construction cannot fail (STYLE.md); everything that can is in open().
D435Source::D435Source(Sys& sys, const D435Options& options)
    : sys_(&sys), opt_(options), dev_{V4l2Device(sys), V4l2Device(sys)} {}

D435Source::~D435Source() { close(); }

void D435Source::close() {
  handedOut_ = false;
  hasHeld_[0] = hasHeld_[1] = false;
  dev_[0].close();
  dev_[1].close();
}

Status D435Source::open(const char* selector) {
  close();
  stats_ = D435Stats{};
  copyStr(selector_, selector ? selector : "auto");
  if (opt_.bufferCount < 4 || opt_.bufferCount > V4l2Device::kMaxBuffers)
    return Status::error(Errc::InvalidArgument, "d435: %u buffers per stream requested, need 4..%u", opt_.bufferCount,
                         V4l2Device::kMaxBuffers);
  return openCamera(selector_, true);
}

// Used by open() and by every reconnection attempt; a reconnection repeats discovery because
// the node numbers can change when the camera re-enumerates.
Status D435Source::openCamera(const char* selector, bool firstTime) {
  // Step 1: discovery and selection.
  D435List list;
  CUBOID_TRY(discoverD435(*sys_, list, opt_.roots));
  Result<int> idx = selectCamera(list, selector);
  if (!idx.isOk()) return idx.status();
  camera_ = list.cameras[idx.value()];
  if (!camera_.complete())
    return Status::error(Errc::NotFound, "d435 %s: depth node %s, colour node %s%s%s", camera_.usbPath,
                         camera_.depthNode[0] ? camera_.depthNode : "missing",
                         camera_.colorNode[0] ? camera_.colorNode : "missing", camera_.problem[0] ? "; " : "",
                         camera_.problem);
  CUBOID_TRY(dev_[0].open(camera_.depthNode));
  CUBOID_TRY(dev_[1].open(camera_.colorNode));

  // Step 2: choose modes. A USB 2 link lacks 848x480 depth and limits rates (D435.md 1, 7.4):
  // lower to the USB2 modes or refuse, as configured; a mode the node does not list is refused.
  depthMode_ = opt_.depth;
  colorMode_ = opt_.color;
  modeNote_[0] = '\0';
  if (!camera_.usb3) {
    char want[40];
    modeText(opt_.depth, want);
    if (opt_.usb2 == Usb2Policy::Refuse)
      return Status::error(Errc::Unsupported,
                           "d435 %s: USB link is %s (%d Mbit/s), not USB 3; depth %s needs USB 3: use a USB 3 port "
                           "and cable, or allow the lower USB 2 mode",
                           camera_.usbPath, camera_.usbVersion[0] ? camera_.usbVersion : "?", camera_.speedMbps, want);
    Result<bool> dOk = dev_[0].supportsMode(opt_.depth);
    Result<bool> cOk = dev_[1].supportsMode(opt_.color);
    if (!dOk.isOk()) return dOk.status();
    if (!cOk.isOk()) return cOk.status();
    if (!dOk.value() || !cOk.value()) {
      depthMode_ = opt_.depthUsb2;
      colorMode_ = opt_.colorUsb2;
      char d[40], c[40];
      modeText(depthMode_, d);
      modeText(colorMode_, c);
      std::snprintf(modeNote_, sizeof modeNote_, "USB %s link (not USB 3): lowered to depth %s, colour %s",
                    camera_.usbVersion[0] ? camera_.usbVersion : "2", d, c);
    }
  }
  for (int s = 0; s < 2; ++s) {
    const V4l2Mode& m = s == 0 ? depthMode_ : colorMode_;
    Result<bool> ok = dev_[s].supportsMode(m);
    if (!ok.isOk()) return ok.status();
    if (!ok.value()) {
      char t[40];
      modeText(m, t);
      return Status::error(Errc::Unsupported, "d435 %s: %s mode %s is not offered by %s (see `cuboid info`)",
                           camera_.usbPath, streamName(s), t, dev_[s].path());
    }
  }

  // Step 3: calibration over HWM, once (a reconnect keeps it: same camera, same tables).
  // A camera that comes back in other modes (e.g. re-plugged into a USB 2 port) would not
  // match that calibration or the consumer's buffers: refuse rather than mislead.
  if (firstTime) {
    CUBOID_TRY(readDeviceCalibration());
  } else if (depthMode_.width != calib_.depth.width || depthMode_.height != calib_.depth.height ||
             colorMode_.width != calib_.color.width || colorMode_.height != calib_.color.height) {
    return Status::error(Errc::Unsupported, "d435 %s: came back with other modes (%s); restart to use them",
                         camera_.usbPath, modeNote_[0] ? modeNote_ : "mode change");
  }
  // Step 4: formats, buffers, stream on.
  return startStreams();
}

Result<CameraCalibration> D435Tables::calibrationFor(int depthWidth, int depthHeight, int colorWidth,
                                                     int colorHeight) const {
  return buildCalibration(depthWidth, depthHeight, colorWidth, colorHeight, coeffs, rgb, haveRec ? &rec : nullptr,
                          depthUnitsM);
}

Status readD435Tables(Sys& sys, V4l2Device& depthNode, const char* usbSysfsPath, bool useUsb, D435Tables& out) {
  out = D435Tables{};
  // The XU channel works while uvcvideo owns the device; libusb bulk only when asked and built.
  XuHwmTransport xu(depthNode);
  HwmTransport* transport = &xu;
  std::unique_ptr<HwmTransport> usb;
  if (useUsb) {
    Result<std::unique_ptr<HwmTransport>> u = openUsbHwmTransport(usbSysfsPath, sys);
    if (u.isOk()) {
      usb = std::move(u.value());
      transport = usb.get();
    }
  }
  Hwm hwm(*transport);
  Result<FirmwareInfo> fw = hwm.readFirmwareInfo();
  if (!fw.isOk()) {
    Status s = fw.status();
    return s.withContext("d435 %s", depthNode.path());
  }
  out.firmware = fw.value();

  // Step 1: the two tables. Each parse copies what it needs out of the HWM reply buffer
  // before the next command reuses it.
  Result<ByteSpan> t25 = hwm.readCalibrationTable(kTableCoefficients);
  if (!t25.isOk()) return t25.status();
  Result<CoefficientsTable> coeffs = parseCoefficientsTable(t25.value());
  if (!coeffs.isOk()) return coeffs.status();
  out.coeffs = coeffs.value();
  Result<ByteSpan> t32 = hwm.readCalibrationTable(kTableRgb);
  if (!t32.isOk()) return t32.status();
  Result<RgbTable> rgb = parseRgbTable(t32.value());
  if (!rgb.isOk()) return rgb.status();
  out.rgb = rgb.value();

  // Step 2: RECPARAMSGET needs FW >= 5.11.9.5 (D435.md 7.13); otherwise rect_params are used.
  if (out.firmware.atLeast(5, 11, 9, 5)) {
    Result<ByteSpan> r = hwm.readRectifiedParams();
    if (r.isOk()) {
      Result<RecParamsList> l = parseRecParams(r.value());
      if (l.isOk()) {
        out.rec = l.value();
        out.haveRec = true;
      }
    }
  }
  // Step 3: depth units: GET_ADV depth table when advanced mode is on, else 1 mm (D435.md 3).
  Result<bool> adv = hwm.readAdvancedMode();
  out.advancedMode = adv.isOk() && adv.value();
  if (out.advancedMode) {
    Result<double> u = hwm.readDepthUnitsM();
    if (!u.isOk()) return u.status();
    out.depthUnitsM = u.value();
  }
  return Status::ok();
}

Status D435Source::readDeviceCalibration() {
  CUBOID_TRY(readD435Tables(*sys_, dev_[0], camera_.usbPath, opt_.useUsbBulkHwm, tables_));
  Result<CameraCalibration> c =
      tables_.calibrationFor(depthMode_.width, depthMode_.height, colorMode_.width, colorMode_.height);
  if (!c.isOk()) return c.status();
  calib_ = c.value();
  return Status::ok();
}

// Depth and colour are configured before either starts, so a refused colour mode does not
// leave a depth stream running.
Status D435Source::startStreams() {
  for (int s = 0; s < 2; ++s) {
    const V4l2Mode& m = s == 0 ? depthMode_ : colorMode_;
    CUBOID_TRY(dev_[s].configure(m, &fmt_[s]));
    // A frame needs at least width*bpp bytes a row; anything less is a driver we do not know.
    const std::uint32_t minLine = static_cast<std::uint32_t>(m.width) * 2u;
    if (fmt_[s].bytesPerLine < minLine || fmt_[s].sizeImage < fmt_[s].bytesPerLine * static_cast<std::uint32_t>(m.height))
      return Status::error(Errc::Unsupported, "d435 %s: %s format has stride %u / size %u for %dx%d", dev_[s].path(),
                           streamName(s), fmt_[s].bytesPerLine, fmt_[s].sizeImage, m.width, m.height);
    CUBOID_TRY(dev_[s].requestBuffers(opt_.bufferCount));
  }
  for (int s = 0; s < 2; ++s) CUBOID_TRY(dev_[s].start());
  hasHeld_[0] = hasHeld_[1] = false;
  handedOut_ = false;
  consecutiveTimeouts_ = 0;
  return Status::ok();
}

// The caller's Frame views die here: this is the "valid until the next call" of FrameSource.
void D435Source::releaseHeld() {
  // Requeue the buffers of the previous frame; errors surface on the next DQBUF/poll.
  for (int s = 0; s < 2; ++s) {
    if (hasHeld_[s]) static_cast<void>(dev_[s].queue(held_[s].index));
    hasHeld_[s] = false;
  }
  handedOut_ = false;
}

// One DQBUF of stream s with the drop rules; returns true when held_[s] holds a usable buffer.
Result<bool> D435Source::take(int s) {
  V4l2Buffer b;
  Result<bool> got = dev_[s].dequeue(b);
  if (!got.isOk()) return got.status();
  if (!got.value()) {
    ++stats_.spuriousWakeups;
    return false;
  }
  // Damaged frames: uvcvideo (nodrop=1) delivers incomplete frames flagged ERROR, and a
  // short bytesused is a partial frame (D435.md 7.5). Drop, count, give the buffer back.
  // bytesused above the mapping would be a driver bug; treat it like a short frame.
  const bool error = (b.flags & V4L2_BUF_FLAG_ERROR) != 0;
  const bool shortBuf = b.bytesUsed < fmt_[s].sizeImage || b.bytesUsed > b.length;
  if (error || shortBuf) {
    if (error)
      ++stats_.errorFlagged;
    else
      ++stats_.shortBuffers;
    Status q = dev_[s].queue(b.index);
    if (!q.isOk()) return q;
    return false;
  }
  // Keep only the newest buffer of each stream: an older one can pair only with an older
  // partner, which has already been consumed or dropped.
  if (hasHeld_[s]) {
    ++stats_.unpaired;
    Status q = dev_[s].queue(held_[s].index);
    if (!q.isOk()) return q;
  }
  held_[s] = b;
  hasHeld_[s] = true;
  return true;
}

// Pairing: the depth and colour sensors run free at the same rate, so matching frames are
// the ones whose timestamps differ by less than half a period; anything further apart can
// only be matched by a later frame of the other stream. No heap use on this path: Status
// messages are inline and all buffers were mapped in open().
Result<SourceState> D435Source::next(Frame& frame) {
  if (!dev_[0].isOpen() || !dev_[1].isOpen())
    return Status::error(Errc::InvalidArgument, "d435: next() before a successful open()");
  if (handedOut_) releaseHeld();
  const int fps = depthMode_.fps < colorMode_.fps ? depthMode_.fps : colorMode_.fps;
  const std::int64_t halfPeriodUs = 500000 / (fps > 0 ? fps : 30);

  // Bounded: each pass dequeues at most one buffer a stream; a pair must turn up within a
  // few periods' worth of buffers or this call reports a skip.
  const int maxPasses = 4 * static_cast<int>(opt_.bufferCount) + 8;
  for (int pass = 0; pass < maxPasses; ++pass) {
    // Step 1: pair when both streams have a buffer within half a frame period.
    if (hasHeld_[0] && hasHeld_[1]) {
      const std::int64_t dt = held_[0].timestampUs - held_[1].timestampUs;
      if (dt <= halfPeriodUs && dt >= -halfPeriodUs) {
        // Our own count, not the V4L2 sequence: that restarts after a reconnection and skips
        // dropped frames, while consumers want increasing numbers.
        frame.number = static_cast<std::uint32_t>(stats_.frames);
        frame.timestampUs = held_[0].timestampUs;
        frame.colorFormat = ColorFormat::Yuyv;
        frame.rgb = ImageView<const Rgb8>{};
        frame.depth = ImageView<const std::uint16_t>{depthMode_.width, depthMode_.height, fmt_[0].bytesPerLine,
                                                     reinterpret_cast<const std::uint16_t*>(held_[0].data)};
        frame.yuyv = ImageView<const std::uint8_t>{colorMode_.width, colorMode_.height, fmt_[1].bytesPerLine,
                                                   held_[1].data};
        handedOut_ = true;
        consecutiveTimeouts_ = 0;
        ++stats_.frames;
        return SourceState::Frame;
      }
      // The older one can never pair with anything newer than its partner: drop it.
      const int older = dt < 0 ? 0 : 1;
      ++stats_.unpaired;
      Status q = dev_[older].queue(held_[older].index);
      hasHeld_[older] = false;
      if (!q.isOk()) return recover(q);
    }
    // Step 2: wait for whichever stream still lacks a buffer (both fds in one poll).
    pollfd fds[2] = {};
    nfds_t nf = 0;
    int which[2] = {0, 0};
    for (int s = 0; s < 2; ++s) {
      if (hasHeld_[s]) continue;
      fds[nf].fd = dev_[s].fd();
      fds[nf].events = POLLIN;
      which[nf] = s;
      ++nf;
    }
    // EINTR (a signal, e.g. Ctrl-C in `cuboid record`) just ends this wait early.
    const int r = sys_->poll(fds, nf, opt_.dequeueTimeoutMs);
    if (r < 0 && r != -EINTR) return recover(Status::error(errcFromErrno(r), "d435: poll: %s", errnoName(r)));
    if (r == 0) {
      ++stats_.timeouts;
      if (++consecutiveTimeouts_ >= opt_.timeoutsBeforeLost)
        return recover(Status::error(Errc::Timeout, "d435 %s: no frames for %d x %d ms", camera_.usbPath,
                                     consecutiveTimeouts_, opt_.dequeueTimeoutMs));
      lastSkip_ = Status::error(Errc::Timeout, "d435: no %s frame within %d ms", streamName(which[0]),
                                opt_.dequeueTimeoutMs);
      return SourceState::Skipped;
    }
    // Step 3: dequeue what is ready; POLLERR is how uvcvideo reports a vanished device.
    for (nfds_t i = 0; i < nf; ++i) {
      const int s = which[i];
      if ((fds[i].revents & (POLLERR | POLLHUP | POLLNVAL)) != 0)
        return recover(Status::error(Errc::DeviceLost, "d435 %s: %s node %s: poll error (device unplugged?)",
                                     camera_.usbPath, streamName(s), dev_[s].path()));
      if ((fds[i].revents & POLLIN) == 0) continue;
      Result<bool> t = take(s);
      if (!t.isOk()) return recover(t.status());
    }
  }
  lastSkip_ = Status::error(Errc::Timeout, "d435: no depth/colour pair within half a frame period after %d buffers",
                            maxPasses);
  return SourceState::Skipped;
}

Result<SourceState> D435Source::recover(const Status& why) {
  // Reconnection: close everything (the old descriptors are dead after an unplug), then try
  // discovery + open with exponential backoff through Sys::sleepUs, bounded by
  // maxReconnectAttempts. Calibration is kept from the first open: the same camera is
  // looked up by serial, so its tables have not changed.
  // Only a lost device (or a device that stopped sending) is worth reconnecting; other
  // errors are bugs or misconfiguration and stop the run with their message.
  if (why.code() != Errc::DeviceLost && why.code() != Errc::Timeout) return why;
  // Prefer the serial (survives a new port), else the USB path, else what the user gave.
  char sel[200];
  copyStr(sel, camera_.serial[0] ? camera_.serial : camera_.usbPath);
  close();
  std::int64_t waitUs = opt_.reconnectBackoffUs;
  Status last = why;
  for (int attempt = 1; attempt <= opt_.maxReconnectAttempts; ++attempt) {
    sys_->sleepUs(waitUs);
    waitUs = waitUs * 2 > opt_.reconnectBackoffMaxUs ? opt_.reconnectBackoffMaxUs : waitUs * 2;
    Status s = openCamera(sel, false);
    if (s.isOk()) {
      ++stats_.reconnects;
      lastSkip_ = Status::error(why.code(), "%s; reconnected after %d attempt(s)", why.message(), attempt);
      return SourceState::Skipped;
    }
    close();
    last = s;
  }
  return Status::error(Errc::DeviceLost, "%s; gave up after %d reconnection attempts (last: %s)", why.message(),
                       opt_.maxReconnectAttempts, last.message());
}

// The app's entry point; prints the USB 2 note once, since FrameSource has no place for it.
Result<std::unique_ptr<FrameSource>> openLiveSource(Sys& sys, const char* pathOrAuto, const D435Options& options) {
  auto src = std::make_unique<D435Source>(sys, options);
  Status s = src->open(pathOrAuto);
  if (!s.isOk()) return s;
  if (src->modeNote()[0] != '\0') std::fprintf(stderr, "cuboid: %s\n", src->modeNote());
  return std::unique_ptr<FrameSource>(std::move(src));
}

}  // namespace cuboid
