// SPDX-License-Identifier: MIT
// What the subcommands share: option parsing helpers, configuration and source set-up.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "cuboid/config.h"
#include "cuboid/detector.h"
#include "cuboid/status.h"
#include "drivers/frame_source.h"
#include "drivers/replay_source.h"

namespace cuboid::app {

/// The bundled sample recording (fixtures/sample), found next to the executable's install
/// location or in the source tree it was built from; "" if neither exists.
std::string bundledSampleDir();

/// The configuration: the built-in default, or the file at `path` (errors name the file,
/// line and key).
Result<Config> loadConfig(const char* path);

/// A frame range "A:B" (inclusive; either side may be empty): frames A..B.
struct FrameRange {
  std::uint32_t first = 0;
  std::uint32_t last = UINT32_MAX;
};
Result<FrameRange> parseFrameRange(const char* text);

/// A distance range "MIN:MAX" in metres (0 <= MIN < MAX) for --range (eval, compare);
/// false when the text is not one.
bool parseDistanceRange(const char* text, double* minM, double* maxM);

/// The options the recording commands (detect, eval, bench) share.
struct RunOptions {
  const char* configPath = nullptr;  ///< --config FILE (argv storage); nullptr: built-in default
  FrameRange range;                  ///< --frames A:B; default: every frame
};

/// What parseRunOption() made of argv[i].
enum class RunOption {
  NotMine,       ///< neither --config nor --frames: i unchanged
  Taken,         ///< option and value stored in RunOptions; i is on the value
  MissingValue,  ///< the option is last on the command line: i unchanged, nothing stored
  BadValue,      ///< --frames value does not parse: *error names it; i is on the value
};

/// Takes argv[i] when it is --config FILE or --frames A:B. Each command reports
/// MissingValue and BadValue in its own words (its usage text and exit code).
RunOption parseRunOption(int argc, char** argv, int& i, RunOptions& opt, Status* error);

/// loadConfig(path); on error prints "cuboid COMMAND: <message>" to stderr and returns
/// false (the caller exits with kExitBadInput).
bool loadConfigOrReport(const char* command, const char* path, Config* out);

/// Creates a detector for a calibration: Detector::create or an ablation (detector/ablations.h).
using DetectorFactory = Result<std::unique_ptr<Detector>> (*)(const Config&, const CameraCalibration&);

/// How openRecordingAndDetector() opens and names things in its messages.
struct RunSetup {
  const char* command = "";                        ///< "eval": messages start "cuboid eval: "
  FrameRange range;                                ///< frames replayed (ReplayOptions)
  DetectorFactory factory = &Detector::create;     ///< which detector
  bool detectorErrorNamesRecording = false;        ///< "cuboid eval: DIR: <message>"
};

/// A recording opened for a run and the detector sized for its calibration (both owned).
struct RecordingRun {
  std::unique_ptr<ReplaySource> source;
  std::unique_ptr<Detector> detector;
};

/// Opens the recording `dir` for setup.range. On error prints "cuboid COMMAND: <message>"
/// (the message names the file and what is wrong) and returns nullptr.
std::unique_ptr<ReplaySource> openRecording(const RunSetup& setup, const std::string& dir);

/// setup.factory(config, calib). On error prints "cuboid COMMAND: <message>" (with
/// detectorErrorNamesRecording: "cuboid COMMAND: DIR: <message>") and returns nullptr.
std::unique_ptr<Detector> createDetector(const RunSetup& setup, const std::string& dir, const Config& config,
                                         const CameraCalibration& calib);

/// openRecording() then createDetector() for its calibration. False (after the message)
/// when either fails; the caller exits with kExitBadInput.
bool openRecordingAndDetector(const RunSetup& setup, const std::string& dir, const Config& config, RecordingRun& out);

/// What nextFrame() got from the source.
enum class NextFrame {
  Ready,    ///< `frame` holds the next frame
  Skipped,  ///< a bad frame was skipped; "cuboid COMMAND: skipped: <why>" is printed
  End,      ///< the recording is over
  Failed,   ///< the source cannot go on; "cuboid COMMAND: <why>" is printed (exit 1)
};

/// source.next(frame) with the messages the frame loops share. failLead / skipLead are
/// printed before the failure / skip message ("\n" ends detect's progress line; "" otherwise).
NextFrame nextFrame(const char* command, FrameSource& source, Frame& frame, const char* failLead = "",
                    const char* skipLead = "");

/// Parses a positive integer option value; errors name the option.
Result<long> parsePositive(const char* option, const char* text, long max);

/// True when `path` is an existing directory.
bool isDirectory(const std::string& path);

/// Creates `path` (and parents) if missing.
Status makeDirectories(const std::string& path);

/// Peak resident set size of this process, bytes (getrusage).
std::size_t peakRssBytes();

}  // namespace cuboid::app
