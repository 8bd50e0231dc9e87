// SPDX-License-Identifier: MIT
// D435Source: live depth + colour from a D435 over V4L2 (no librealsense), as a FrameSource.
#pragma once

#include <cstdint>
#include <memory>

#include "cuboid/camera.h"
#include "drivers/d435_calibration.h"
#include "drivers/d435_discovery.h"
#include "drivers/d435_hwm.h"
#include "drivers/frame_source.h"
#include "drivers/v4l2_device.h"
#include "platform/sys.h"

namespace cuboid {

/// Everything read from the device over HWM at start-up.
struct D435Tables {
  FirmwareInfo firmware;
  CoefficientsTable coeffs;
  RgbTable rgb;
  RecParamsList rec;
  bool haveRec = false;        ///< RECPARAMSGET answered (FW >= 5.11.9.5)
  bool advancedMode = false;   ///< UAMG said advanced mode is on
  double depthUnitsM = 0.001;  ///< GET_ADV depth units, or the 1 mm default

  /// The calibration for streams of these sizes (see buildCalibration()).
  Result<CameraCalibration> calibrationFor(int depthWidth, int depthHeight, int colorWidth, int colorHeight) const;
};

/// Reads GVD, tables 25 and 32, RECPARAMSGET (when the FW has it), UAMG and the depth units
/// over the XU of `depthNode` (an open depth node), or over libusb bulk first when `useUsb`
/// and available. Errors name the command and the table. Set-up only.
Status readD435Tables(Sys& sys, V4l2Device& depthNode, const char* usbSysfsPath, bool useUsb, D435Tables& out);

/// What to do when the camera sits on a USB 2 link (848x480 depth is not offered there,
/// D435.md 1 / 7.4).
enum class Usb2Policy {
  Lower,   ///< switch to depthUsb2 / colorUsb2 and say so in modeNote()
  Refuse,  ///< open() fails with Unsupported and a message saying to use a USB 3 port
};

/// Configuration of a live source. Defaults: depth 848x480 Z16 @30, colour 640x360 YUYV @30.
struct D435Options {
  V4l2Mode depth{kFourccZ16, 848, 480, 30};
  V4l2Mode color{kFourccYuyv, 640, 360, 30};
  /// Modes used on USB 2 when `usb2 == Lower` (librealsense's USB2 defaults, D435.md 1).
  V4l2Mode depthUsb2{kFourccZ16, 640, 480, 15};
  V4l2Mode colorUsb2{kFourccYuyv, 640, 480, 15};
  Usb2Policy usb2 = Usb2Policy::Lower;
  std::uint32_t bufferCount = 4;      ///< per stream, >= 4 (fewer halves the rate, D435.md 7.5)
  int dequeueTimeoutMs = 1000;        ///< poll time-out for one wait; a time-out skips a frame
  int timeoutsBeforeLost = 5;         ///< consecutive time-outs treated as a lost device
  int maxReconnectAttempts = 10;      ///< after an unplug; then next() fails with DeviceLost
  std::int64_t reconnectBackoffUs = 200000;     ///< first wait, doubled each attempt
  std::int64_t reconnectBackoffMaxUs = 2000000; ///< cap of the wait
  bool useUsbBulkHwm = false;         ///< try the libusb bulk HWM channel first (needs libusb build)
  DiscoveryRoots roots;               ///< sysfs and /dev (tests point these at a fake tree)
};

/// Capture counters since open() (what was dropped and why).
struct D435Stats {
  std::uint64_t frames = 0;          ///< paired frames handed out
  std::uint64_t errorFlagged = 0;    ///< buffers with V4L2_BUF_FLAG_ERROR, dropped
  std::uint64_t shortBuffers = 0;    ///< buffers with bytesused below the frame size, dropped
  std::uint64_t unpaired = 0;        ///< buffers dropped because no partner was within half a period
  std::uint64_t spuriousWakeups = 0; ///< poll said ready but DQBUF gave EAGAIN
  std::uint64_t timeouts = 0;        ///< waits that reached dequeueTimeoutMs
  std::uint64_t reconnects = 0;      ///< successful reconnections after a loss
};

/// One D435. open() discovers, configures and starts both streams and reads the device's
/// calibration over HWM; next() pairs a depth and a colour buffer whose timestamps are within
/// half a frame period and hands out a Frame whose depth and yuyv views point straight into
/// the mmap'd buffers (no copy). Those buffers go back to the driver at the next next() call
/// or close(). frame.number counts frames handed out (0, 1, 2, ... across reconnections);
/// frame.timestampUs is the depth buffer's CLOCK_MONOTONIC time. next() never allocates.
class D435Source final : public FrameSource {
public:
  D435Source(Sys& sys, const D435Options& options);
  ~D435Source() override;
  D435Source(const D435Source&) = delete;
  D435Source& operator=(const D435Source&) = delete;

  /// `selector` as selectCamera(): "auto", a /dev/videoN, a USB sysfs path or a serial.
  Status open(const char* selector);
  void close();

  const CameraCalibration& calibration() const override { return calib_; }
  /// Frame, or Skipped (a time-out, a reconnection; lastSkip() says which), or an error when
  /// the device is gone for good (DeviceLost) or misbehaves. Never End.
  Result<SourceState> next(Frame& frame) override;
  const Status& lastSkip() const override { return lastSkip_; }

  const D435Camera& camera() const { return camera_; }
  const FirmwareInfo& firmware() const { return tables_.firmware; }
  const V4l2Mode& depthMode() const { return depthMode_; }
  const V4l2Mode& colorMode() const { return colorMode_; }
  /// Non-empty when the mode was lowered for USB 2, or calibration fell back (e.g. no
  /// RECPARAMSGET): a sentence for the log.
  const char* modeNote() const { return modeNote_; }
  const D435Stats& stats() const { return stats_; }
  /// The tables as read (for `cuboid info`).
  const D435Tables& tables() const { return tables_; }

private:
  Status openCamera(const char* selector, bool firstTime);
  Status readDeviceCalibration();
  Status startStreams();
  void releaseHeld();
  Result<SourceState> recover(const Status& why);
  /// Dequeues one buffer of stream s (0 depth, 1 colour) into held_[s]; false if none usable.
  Result<bool> take(int s);

  Sys* sys_;
  D435Options opt_;
  char selector_[200] = {};
  D435Camera camera_;
  D435Tables tables_;
  CameraCalibration calib_;
  V4l2Mode depthMode_, colorMode_;
  V4l2Format fmt_[2];
  V4l2Device dev_[2];          // 0 depth, 1 colour
  V4l2Buffer held_[2];
  bool hasHeld_[2] = {false, false};
  bool handedOut_ = false;     // held_ buffers are in the caller's Frame
  int consecutiveTimeouts_ = 0;
  char modeNote_[200] = {};
  Status lastSkip_;
  D435Stats stats_;
};

/// Opens a live D435 for the app: discovery + D435Source::open(). `pathOrAuto` is "auto" or a
/// device selector (see selectCamera()).
Result<std::unique_ptr<FrameSource>> openLiveSource(Sys& sys, const char* pathOrAuto, const D435Options& options);

}  // namespace cuboid
