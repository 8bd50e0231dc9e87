// SPDX-License-Identifier: MIT
// cuboid bench: time the detector over a recording held in memory (how speed is reported).
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/common.h"
#include "drivers/replay_source.h"
#include "eval/scoring.h"
#include "platform/sys.h"

namespace cuboid::app {
namespace {

constexpr const char* kUsage =
    "usage: cuboid bench RECORDING [--passes N] [--config FILE] [--frames A:B] [--max-frames M]\n"
    "\n"
    "Loads the recording's frames into memory once (at most M, default 300), then runs the\n"
    "detector over them N times (default 5) on this thread. Prints, per stage (colour,\n"
    "geometry) and for the whole frame, the median and p99 time in ms; the same for frames\n"
    "with and without colour candidates; frames/s; and the process's peak memory (RSS).\n"
    "Timing is wall-clock on one core: stop other work on the machine for stable numbers.\n"
    "\n"
    "exit: 0 ok, 1 bad input, 2 usage\n";

struct StoredFrame {
  Image<Rgb8> rgb;
  Image<std::uint16_t> depth;
  std::uint32_t number = 0;
};

void copyFrame(const Frame& f, StoredFrame& out) {
  out.number = f.number;
  out.rgb.allocate(f.rgb.width, f.rgb.height);
  out.depth.allocate(f.depth.width, f.depth.height);
  for (int y = 0; y < f.rgb.height; ++y)
    std::memcpy(out.rgb.row(y), f.rgb.row(y), static_cast<std::size_t>(f.rgb.width) * sizeof(Rgb8));
  for (int y = 0; y < f.depth.height; ++y)
    std::memcpy(out.depth.row(y), f.depth.row(y), static_cast<std::size_t>(f.depth.width) * sizeof(std::uint16_t));
}

void printRow(const char* name, const std::vector<double>& ms) {
  if (ms.empty()) {
    std::printf("  %-28s %8s %9s %9s\n", name, "-", "-", "-");
    return;
  }
  std::printf("  %-28s %8zu %9.3f %9.3f\n", name, ms.size(), eval::percentile(ms, 50), eval::percentile(ms, 99));
}

}  // namespace

int runBench(int argc, char** argv) {
  std::string recording;
  RunOptions run;  // --config, --frames
  Status error;
  long passes = 5, maxFrames = 300;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const bool hasValue = i + 1 < argc;
    if (std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0) {
      std::fputs(kUsage, stdout);
      return kExitOk;
    }
    Result<long> number = 0L;
    if (std::strcmp(a, "--passes") == 0 && hasValue) {
      number = parsePositive(a, argv[++i], 100000);
      if (number.isOk()) passes = number.value();
    } else if (std::strcmp(a, "--max-frames") == 0 && hasValue) {
      number = parsePositive(a, argv[++i], 100000);
      if (number.isOk()) maxFrames = number.value();
    } else if (const RunOption shared = parseRunOption(argc, argv, i, run, &error);
               shared == RunOption::Taken || shared == RunOption::BadValue) {
      if (shared == RunOption::BadValue) number = error;
    } else if (a[0] == '-' || !recording.empty()) {
      std::fprintf(stderr, "cuboid bench: unexpected argument \"%s\"\n\n%s", a, kUsage);
      return kExitUsage;
    } else {
      recording = a;
    }
    if (!number.isOk()) {
      std::fprintf(stderr, "cuboid bench: %s\n\n%s", number.status().message(), kUsage);
      return kExitUsage;
    }
  }
  if (recording.empty()) {
    std::fprintf(stderr, "cuboid bench: no recording given\n\n%s", kUsage);
    return kExitUsage;
  }
  Config config;
  if (!loadConfigOrReport("bench", run.configPath, &config)) return kExitBadInput;
  RunSetup setup;
  setup.command = "bench";
  setup.range = run.range;
  const std::unique_ptr<ReplaySource> src = openRecording(setup, recording);
  if (!src) return kExitBadInput;

  // Step 1: every frame into memory, so disk speed is not measured.
  std::vector<StoredFrame> frames;
  frames.reserve(static_cast<std::size_t>(maxFrames));
  Frame f;
  while (frames.size() < static_cast<std::size_t>(maxFrames)) {
    const NextFrame got = nextFrame("bench", *src, f);
    if (got == NextFrame::Failed) return kExitBadInput;
    if (got == NextFrame::End) break;
    if (got == NextFrame::Skipped) continue;
    frames.emplace_back();
    copyFrame(f, frames.back());
  }
  if (frames.empty()) {
    std::fprintf(stderr, "cuboid bench: %s has no readable frames\n", recording.c_str());
    return kExitBadInput;
  }
  // The detector only after the frames are in memory, so a recording's read errors are
  // reported before a detector error (the order `cuboid bench` has always had).
  const std::unique_ptr<Detector> det = createDetector(setup, recording, config, src->calibration());
  if (!det) return kExitBadInput;

  // Step 2: the passes. The first pass warms caches and is timed like the others.
  std::vector<double> total, color, geometry, withCandidates, empty;
  const std::size_t samples = frames.size() * static_cast<std::size_t>(passes);
  for (auto* v : {&total, &color, &geometry, &withCandidates, &empty}) v->reserve(samples);
  Sys& sys = posixSys();
  const std::int64_t t0 = sys.monotonicUs();
  for (long p = 0; p < passes; ++p) {
    for (const StoredFrame& s : frames) {
      Frame in;
      in.number = s.number;
      in.colorFormat = ColorFormat::Rgb8;
      in.rgb = s.rgb.view();
      in.depth = s.depth.view();
      const FrameResult r = det->process(in);
      total.push_back(r.ms);
      color.push_back(r.stats.stageMs[static_cast<int>(Stage::Color)]);
      geometry.push_back(r.stats.stageMs[static_cast<int>(Stage::Geometry)]);
      (r.stats.get(Counter::Candidates) > 0 ? withCandidates : empty).push_back(r.ms);
    }
  }
  const double seconds = static_cast<double>(sys.monotonicUs() - t0) * 1e-6;

  std::printf("cuboid bench: %s, %zu frames x %ld passes\n\n", recording.c_str(), frames.size(), passes);
  std::printf("  %-28s %8s %9s %9s\n", "stage", "samples", "median ms", "p99 ms");
  printRow("colour", color);
  printRow("geometry", geometry);
  printRow("whole frame", total);
  printRow("frames with candidates", withCandidates);
  printRow("frames without candidates", empty);
  std::printf("\n  %.1f frames/s (wall clock, including the loop)\n", static_cast<double>(samples) / seconds);
  std::printf("  peak RSS %.1f MB (includes the %zu frames held in memory, %.1f MB)\n",
              static_cast<double>(peakRssBytes()) / 1e6, frames.size(),
              static_cast<double>(frames.size() * (frames[0].rgb.strideBytes() * static_cast<std::size_t>(frames[0].rgb.height()) +
                                                   frames[0].depth.strideBytes() * static_cast<std::size_t>(frames[0].depth.height()))) /
                  1e6);
  return kExitOk;
}

}  // namespace cuboid::app
