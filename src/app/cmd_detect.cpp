// SPDX-License-Identifier: MIT
// cuboid detect: run the detector over a recording or a live D435; JSON Lines on stdout.
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "app/commands.h"
#include "app/common.h"
#include "app/live_device.h"
#include "color/hsv.h"
#include "drivers/d435_discovery.h"
#include "drivers/d435_source.h"
#include "drivers/replay_source.h"
#include "io/detection_jsonl.h"
#include "overlay/overlay.h"
#include "platform/sys.h"

namespace cuboid::app {
namespace {

constexpr const char* kUsage =
    "usage: cuboid detect [RECORDING] [--device PATH|auto] [--config FILE] [--frames A:B]\n"
    "                     [--overlay DIR] [--no-progress]\n"
    "\n"
    "Detects bricks in every frame and writes one JSON line a frame to standard output\n"
    "(format: ../shared/RECORDING.md \"Detections\"); logs and progress go to standard error.\n"
    "\n"
    "  RECORDING          a recording directory (camera.json + NNNNNN.color.ppm/.depth.pgm).\n"
    "                     Without RECORDING and --device: a D435 if one is attached, else the\n"
    "                     bundled sample recording (fixtures/sample).\n"
    "  --device PATH|auto a live D435 (its depth node /dev/videoN, or auto); runs until\n"
    "                     interrupted or --frames is done\n"
    "  --config FILE      detector configuration (JSON; default: the built-in one, which\n"
    "                     equals config/default.json)\n"
    "  --frames A:B       only frames numbered A..B, inclusive (\"5:\", \":20\", \"7:7\")\n"
    "  --overlay DIR      write DIR/NNNNNN.overlay.png: the colour frame with detections and\n"
    "                     regions drawn in their class colours\n"
    "  --no-progress      no progress line on standard error (default: shown on a terminal)\n"
    "  --fake-device DIR  test hook: a simulated D435 answering from DIR (fixtures/devices/d435)\n"
    "\n"
    "exit: 0 ok (skipped bad frames are reported on stderr), 1 bad input that stopped the\n"
    "run, 2 usage error\n";

volatile std::sig_atomic_t gStop = 0;
void onSignal(int) { gStop = 1; }

struct Options {
  std::string recording;
  std::string device;
  RunOptions run;  // --config, --frames
  std::string overlayDir;
  const char* fakeDevice = nullptr;  // test hook: a fake D435 (fixtures/devices/...)
  bool progress = true;
};

__attribute__((format(printf, 1, 2))) int usageError(const char* fmt, ...) {
  std::fprintf(stderr, "cuboid detect: ");
  va_list args;
  va_start(args, fmt);
  std::vfprintf(stderr, fmt, args);
  va_end(args);
  std::fprintf(stderr, "\n\n%s", kUsage);
  return kExitUsage;
}

}  // namespace

int runDetect(int argc, char** argv) {
  Options opt;
  Status error;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) return nullptr;
      (void)name;
      return argv[++i];
    };
    if (std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0) {
      std::fputs(kUsage, stdout);
      return kExitOk;
    } else if (std::strcmp(a, "--device") == 0) {
      const char* v = value(a);
      if (!v) return usageError("%s needs a value (a /dev/videoN path or auto)", a);
      opt.device = v;
    } else if (const RunOption shared = parseRunOption(argc, argv, i, opt.run, &error); shared != RunOption::NotMine) {
      if (shared == RunOption::MissingValue)
        return usageError("%s needs %s", a, std::strcmp(a, "--config") == 0 ? "a file" : "a range A:B");
      if (shared == RunOption::BadValue) return usageError("%s", error.message());
    } else if (std::strcmp(a, "--overlay") == 0) {
      const char* v = value(a);
      if (!v) return usageError("%s needs a directory", a);
      opt.overlayDir = v;
    } else if (std::strcmp(a, "--fake-device") == 0) {
      if (!(opt.fakeDevice = value(a))) return usageError("%s needs a directory", a);
    } else if (std::strcmp(a, "--no-progress") == 0) {
      opt.progress = false;
    } else if (a[0] == '-') {
      return usageError("unknown option \"%s\"", a);
    } else if (opt.recording.empty()) {
      opt.recording = a;
    } else {
      return usageError("more than one recording given (\"%s\")", a);
    }
  }
  if (!opt.recording.empty() && !opt.device.empty())
    return usageError("give a RECORDING or --device, not both");

  Config config;
  if (!loadConfigOrReport("detect", opt.run.configPath, &config)) return kExitBadInput;
  RunSetup setup;
  setup.command = "detect";
  setup.range = opt.run.range;

  // Step 1: the source. No argument: a camera if one is attached, else the bundled sample.
  Sys& sys = posixSys();
  LiveDevice live;
  if (opt.recording.empty()) {
    Status ls = live.init(opt.fakeDevice);
    if (!ls.isOk()) {
      std::fprintf(stderr, "cuboid detect: %s\n", ls.message());
      return kExitBadInput;
    }
    if (opt.device.empty()) {
      D435List cameras;
      if (discoverD435(live.sys(), cameras).isOk() && cameras.count > 0) opt.device = "auto";
    }
  }
  std::unique_ptr<FrameSource> source;
  std::size_t total = 0;
  if (!opt.device.empty()) {
    Result<std::unique_ptr<FrameSource>> cam = openLiveSource(live.sys(), opt.device.c_str(), D435Options{});
    if (!cam.isOk()) {
      std::fprintf(stderr, "cuboid detect: --device %s: %s\n", opt.device.c_str(), cam.status().message());
      return kExitBadInput;
    }
    source = std::move(cam.value());
    std::fprintf(stderr, "cuboid detect: live from %s%s (Ctrl-C stops)\n", opt.device.c_str(),
                 live.isFake() ? " (fake device)" : "");
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
  } else {
    if (opt.recording.empty()) {
      opt.recording = bundledSampleDir();
      if (opt.recording.empty()) {
        std::fprintf(stderr, "cuboid detect: no camera attached and no bundled sample found\n");
        return kExitBadInput;
      }
      std::fprintf(stderr, "cuboid detect: no camera attached; running on the bundled sample recording %s\n",
                   opt.recording.c_str());
    }
    std::unique_ptr<ReplaySource> replay = openRecording(setup, opt.recording);
    if (!replay) return kExitBadInput;
    total = replay->frameCount();
    source = std::move(replay);
  }
  const bool isLive = !opt.device.empty();

  // Step 2: the detector, sized once for this calibration and configuration.
  const std::unique_ptr<Detector> created = createDetector(setup, opt.recording, config, source->calibration());
  if (!created) return kExitBadInput;
  Detector& detector = *created;

  overlay::OverlayRenderer renderer;
  if (!opt.overlayDir.empty()) {
    Status s = makeDirectories(opt.overlayDir);
    if (!s.isOk()) {
      std::fprintf(stderr, "cuboid detect: --overlay %s: %s\n", opt.overlayDir.c_str(), s.message());
      return kExitBadInput;
    }
    renderer.configure(source->calibration().color.width, source->calibration().color.height);
  }
  // Live colour is YUYV: overlays need it as RGB, converted into this one buffer.
  Image<Rgb8> overlayRgb;
  if (!opt.overlayDir.empty() && isLive)
    overlayRgb.allocate(source->calibration().color.width, source->calibration().color.height);

  // Step 3: the frame loop. Output lines are formatted into one fixed buffer.
  static char line[io::kMaxDetectionLine];
  const bool showProgress = opt.progress && ::isatty(STDERR_FILENO) == 1;
  std::size_t done = 0, skipped = 0, detections = 0;
  const auto start = std::chrono::steady_clock::now();
  Frame frame;
  while (!gStop) {
    // A failure always starts on a new line; a skip only when a progress line is open.
    const NextFrame got = nextFrame("detect", *source, frame, "\n", showProgress ? "\n" : "");
    if (got == NextFrame::Failed) return kExitBadInput;
    if (got == NextFrame::End) break;
    if (got == NextFrame::Skipped) {
      ++skipped;
      continue;
    }
    // Live frames are numbered by the camera; --frames A:B then selects by that number.
    if (isLive && frame.number < opt.run.range.first) continue;
    if (isLive && frame.number > opt.run.range.last) break;
    const FrameResult result = detector.process(frame);
    detections += result.detections.size();
    const std::size_t n = io::formatDetectionLine(result, detector.classNames(),
                                                  MutableByteSpan(reinterpret_cast<unsigned char*>(line), sizeof line));
    std::fwrite(line, 1, n, stdout);
    if (!opt.overlayDir.empty()) {
      ImageView<const Rgb8> rgb = frame.rgb;
      if (frame.colorFormat == ColorFormat::Yuyv) {
        convertYuyvToRgb(frame.yuyv, overlayRgb.view());
        rgb = overlayRgb.view().asConst();
      }
      const ByteSpan png = renderer.render(rgb, result, detector.config());
      char path[4096];
      std::snprintf(path, sizeof path, "%s/%06u.overlay.png", opt.overlayDir.c_str(), frame.number);
      if (writeWholeFile(sys, path, png.data(), png.size()) != 0)
        std::fprintf(stderr, "cuboid detect: cannot write %s\n", path);
    }
    ++done;
    if (showProgress) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double fps = s > 0 ? static_cast<double>(done) / s : 0;
      const double eta = fps > 0 && total > done + skipped ? static_cast<double>(total - done - skipped) / fps : 0;
      std::fprintf(stderr, "\r  %zu/%zu frames  %.1f frames/s  ETA %.0f s   ", done + skipped, total, fps, eta);
    }
  }
  std::fflush(stdout);
  if (showProgress) std::fprintf(stderr, "\n");
  std::fprintf(stderr, "cuboid detect: %zu frames, %zu skipped, %zu detections%s%s\n", done, skipped, detections,
               opt.overlayDir.empty() ? "" : "; overlays in ", opt.overlayDir.c_str());
  return kExitOk;
}

}  // namespace cuboid::app
