// SPDX-License-Identifier: MIT
// RecordingWriter: writes a recording directory (../shared/RECORDING.md) through Sys.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cuboid/camera.h"
#include "cuboid/image_view.h"
#include "cuboid/status.h"
#include "io/truth_jsonl.h"
#include "platform/sys.h"

namespace cuboid {

/// Writes a recording that ReplaySource (and any Netpbm tool) reads back:
///
///   auto w = RecordingWriter::create(posixSys(), "out/rec", calib);   // mkdir + camera.json
///   if (!w.isOk()) { log(w.status().message()); return 1; }
///   for (...) {
///     CUBOID_TRY(w.value()->writeFrame(n, rgbView, depthView));       // NNNNNN.color.ppm/.depth.pgm
///     CUBOID_TRY(w.value()->appendTruth(truthFrame));                  // optional: truth.jsonl line
///   }
///   CUBOID_TRY(w.value()->close());                                    // flushes truth.jsonl
///
/// Used by `cuboid synth` (frames + truth) and `cuboid record` (live frames, no truth).
/// create() allocates one encode buffer for the larger image and a path buffer; writeFrame()
/// then does not allocate (it is safe inside a capture loop). appendTruth() builds its line
/// in a std::string (it allocates; truth is written by tools, not in the capture loop).
/// Not thread-safe. Files are written in place (no temp + rename): a crash mid-frame leaves a
/// truncated file that ReplaySource reports and skips.
class RecordingWriter {
public:
  /// Creates `dir` (its parent must exist; an existing EMPTY-of-frames directory is
  /// accepted) and writes camera.json. Errors: InvalidArgument (calibration fails
  /// validateCalibration, or the directory already holds NNNNNN.* frame files: a second
  /// recording would interleave with the first), Io (mkdir/write failed, naming the path
  /// and errno).
  static Result<std::unique_ptr<RecordingWriter>> create(Sys& sys, const char* dir, const CameraCalibration& calib);

  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  /// Writes `<dir>/NNNNNN.color.ppm` (P6, maxval 255) and `<dir>/NNNNNN.depth.pgm` (P5,
  /// maxval 65535, big-endian). `number` must be <= 999999 and greater than the previous
  /// frame's (gaps are fine). The images must have camera.json's color and depth sizes.
  /// Errors: OutOfRange (number), InvalidArgument (order, size, empty view), Io (write).
  /// Does not allocate.
  Status writeFrame(std::uint32_t number, const ImageView<const Rgb8>& rgb, const ImageView<const std::uint16_t>& depth);

  /// Appends one line to `<dir>/truth.jsonl` (created on the first call). Frame numbers must
  /// increase, as parseTruthJsonl() requires. Errors: InvalidArgument (order), Io.
  Status appendTruth(const io::TruthFrame& frame);

  /// Closes truth.jsonl if open. Idempotent; the destructor calls it (ignoring errors), so
  /// call it yourself to see a failed close.
  Status close();

  std::uint32_t framesWritten() const { return framesWritten_; }
  const std::string& directory() const { return dir_; }
  const CameraCalibration& calibration() const { return calib_; }

private:
  RecordingWriter() = default;
  const char* framePath(std::uint32_t number, const char* suffix);
  Status writeBuffer(const char* path, std::size_t bytes);

  Sys* sys_ = nullptr;
  std::string dir_;
  CameraCalibration calib_;
  std::vector<unsigned char> buffer_;
  std::vector<char> path_;
  std::uint32_t framesWritten_ = 0;
  std::int64_t lastFrame_ = -1;
  std::int64_t lastTruthFrame_ = -1;
  int truthFd_ = -1;
};

}  // namespace cuboid
