// SPDX-License-Identifier: MIT
// cuboid record: live D435 frames -> a recording directory (../shared/RECORDING.md).
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "app/commands.h"
#include "app/live_device.h"
#include "color/hsv.h"
#include "drivers/d435_source.h"
#include "drivers/recording_writer.h"

namespace cuboid::app {
namespace {

// Ctrl-C / SIGTERM end the recording after the current frame, so the last files are whole
// and the summary still prints.
volatile std::sig_atomic_t gStop = 0;
void onSignal(int) { gStop = 1; }

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: cuboid record --device PATH|auto [OPTIONS] OUT\n"
               "\n"
               "Records a live D435 into the directory OUT (created; its parent must exist):\n"
               "camera.json from the device's own calibration, NNNNNN.color.ppm (YUYV converted\n"
               "to RGB, BT.601) and NNNNNN.depth.pgm (raw Z16, 16-bit big-endian). `cuboid detect OUT`\n"
               "replays it. Stops after --frames N, or on Ctrl-C.\n"
               "\n"
               "  --device PATH|auto   the camera: auto, a /dev/videoN of it, USB sysfs path or serial\n"
               "  --frames N           number of frames to write (default: until Ctrl-C)\n"
               "  --depth WxH@FPS      depth mode (default 848x480@30)\n"
               "  --color WxH@FPS      colour mode (default 640x360@30)\n"
               "  --usb2 lower|refuse  on a USB 2 link: lower to 640x480@15 (default) or refuse\n"
               "  --buffers N          V4L2 buffers per stream, 4..16 (default 4)\n");
}

}  // namespace

int runRecord(int argc, char** argv) {
  const char* device = nullptr;
  const char* fakeDir = nullptr;
  const char* out = nullptr;
  long frames = 0;
  D435Options opt;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const bool hasValue = i + 1 < argc;
    if (std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0) {
      usage(stdout);
      return kExitOk;
    } else if (std::strcmp(a, "--device") == 0 && hasValue) {
      device = argv[++i];
    } else if (std::strcmp(a, "--fake-device") == 0 && hasValue) {
      fakeDir = argv[++i];  // test hook, see live_device.h
    } else if (std::strcmp(a, "--frames") == 0 && hasValue) {
      char* end = nullptr;
      frames = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || frames <= 0 || frames > 999999) {
        std::fprintf(stderr, "cuboid record: --frames wants 1..999999, got \"%s\"\n", argv[i]);
        return kExitUsage;
      }
    } else if ((std::strcmp(a, "--depth") == 0 || std::strcmp(a, "--color") == 0) && hasValue) {
      V4l2Mode& m = a[2] == 'd' ? opt.depth : opt.color;
      if (!parseModeArg(argv[++i], m)) {
        std::fprintf(stderr, "cuboid record: %s wants WxH@FPS (e.g. 848x480@30), got \"%s\"\n", a, argv[i]);
        return kExitUsage;
      }
    } else if (std::strcmp(a, "--usb2") == 0 && hasValue) {
      const char* v = argv[++i];
      if (std::strcmp(v, "lower") == 0) {
        opt.usb2 = Usb2Policy::Lower;
      } else if (std::strcmp(v, "refuse") == 0) {
        opt.usb2 = Usb2Policy::Refuse;
      } else {
        std::fprintf(stderr, "cuboid record: --usb2 wants lower or refuse, got \"%s\"\n", v);
        return kExitUsage;
      }
    } else if (std::strcmp(a, "--buffers") == 0 && hasValue) {
      opt.bufferCount = static_cast<std::uint32_t>(std::strtoul(argv[++i], nullptr, 10));
    } else if (a[0] == '-') {
      std::fprintf(stderr, "cuboid record: unknown or incomplete option \"%s\"\n\n", a);
      usage(stderr);
      return kExitUsage;
    } else if (out == nullptr) {
      out = a;
    } else {
      std::fprintf(stderr, "cuboid record: more than one output directory (\"%s\", \"%s\")\n", out, a);
      return kExitUsage;
    }
  }
  if (device == nullptr || out == nullptr) {
    std::fprintf(stderr, "cuboid record: %s\n\n", device == nullptr ? "--device is required" : "OUT is required");
    usage(stderr);
    return kExitUsage;
  }

  // Step 1: the camera (real, or the fake test hook) and its calibration.
  LiveDevice live;
  Status ls = live.init(fakeDir);
  if (!ls.isOk()) {
    std::fprintf(stderr, "cuboid record: %s\n", ls.message());
    return kExitBadInput;
  }
  D435Source src(live.sys(), opt);
  Status os = src.open(device);
  if (!os.isOk()) {
    std::fprintf(stderr, "cuboid record: %s\n", os.message());
    return kExitBadInput;
  }
  if (src.modeNote()[0] != '\0') std::fprintf(stderr, "cuboid record: %s\n", src.modeNote());

  // Step 2: the writer (camera.json now) and one RGB image, both sized before the loop.
  Result<std::unique_ptr<RecordingWriter>> w = RecordingWriter::create(posixSys(), out, src.calibration());
  if (!w.isOk()) {
    std::fprintf(stderr, "cuboid record: %s\n", w.status().message());
    return kExitBadInput;
  }
  Image<Rgb8> rgb(src.colorMode().width, src.colorMode().height);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);

  // Step 3: the loop. Skips (time-outs, reconnections) are logged and recording goes on;
  // an unrecoverable device error ends it, keeping the frames written so far.
  // Frame numbers count written frames from 0: the V4L2 sequence restarts after a
  // reconnection, but RECORDING.md wants them increasing.
  int exitCode = kExitOk;
  std::uint32_t number = 0;
  while (!gStop && (frames == 0 || number < static_cast<std::uint32_t>(frames))) {
    Frame f;
    Result<SourceState> r = src.next(f);
    if (!r.isOk()) {
      std::fprintf(stderr, "cuboid record: %s\n", r.status().message());
      exitCode = kExitBadInput;
      break;
    }
    if (r.value() != SourceState::Frame) {
      std::fprintf(stderr, "cuboid record: frame skipped: %s\n", src.lastSkip().message());
      continue;
    }
    // YUYV -> RGB with the colour stage's routine (BT.601 studio swing, librealsense's
    // coefficients 298/409/100/208/516 / 256, src/color/hsv.h), so replaying the PPM gives
    // the detector the same RGB it computes from YUYV live. Depth is written untouched.
    convertYuyvToRgb(f.yuyv, rgb.view());
    Status ws = w.value()->writeFrame(number, rgb.view().asConst(), f.depth);
    if (!ws.isOk()) {
      std::fprintf(stderr, "cuboid record: %s\n", ws.message());
      exitCode = kExitBadInput;
      break;
    }
    ++number;
  }
  Status cs = w.value()->close();
  if (!cs.isOk() && exitCode == kExitOk) {
    std::fprintf(stderr, "cuboid record: %s\n", cs.message());
    exitCode = kExitBadInput;
  }
  const D435Stats& st = src.stats();
  std::fprintf(stderr,
               "cuboid record: wrote %u frame(s) to %s (dropped: %llu error-flagged, %llu short, %llu unpaired; "
               "%llu time-out(s), %llu reconnection(s))\n",
               number, out, static_cast<unsigned long long>(st.errorFlagged),
               static_cast<unsigned long long>(st.shortBuffers), static_cast<unsigned long long>(st.unpaired),
               static_cast<unsigned long long>(st.timeouts), static_cast<unsigned long long>(st.reconnects));
  return exitCode;
}

}  // namespace cuboid::app
