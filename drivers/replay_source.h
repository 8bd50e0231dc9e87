// SPDX-License-Identifier: MIT
// ReplaySource: frames of a recording directory (../shared/RECORDING.md) as a FrameSource.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cuboid/camera.h"
#include "cuboid/image_view.h"
#include "cuboid/span.h"
#include "cuboid/status.h"
#include "drivers/frame_source.h"
#include "platform/sys.h"

namespace cuboid {

/// Which frames of a recording to replay.
struct ReplayOptions {
  std::uint32_t firstFrame = 0;       ///< first frame number replayed (inclusive)
  std::uint32_t lastFrame = 999999;   ///< last frame number replayed (inclusive)
};

/// Replays a recording directory: camera.json plus NNNNNN.color.ppm / NNNNNN.depth.pgm pairs
/// (six digits, any start, gaps allowed; other files such as truth.jsonl or *.label.pgm are
/// ignored). Everything that allocates happens in open(): the directory listing, camera.json,
/// ONE file buffer sized for the larger of the two encoded images (plus kHeaderSlackBytes for
/// header comments) and the colour and depth images, sized from camera.json. next() then
/// reads each file into the buffer through Sys and decodes it into the images without
/// allocating. Frames come in increasing frame number. Not thread-safe.
///
/// A frame that lacks one half, or whose file is unreadable, truncated, larger than the
/// buffer, or disagrees with camera.json (size, magic, maxval), gives SourceState::Skipped;
/// lastSkip() then names the file and the problem, e.g.
/// "rec/000004.depth.pgm: size 640x480 differs from the expected 848x480", and the next
/// call goes on with the following frame.
class ReplaySource final : public FrameSource {
public:
  /// Room for '#' comments in a Netpbm header beyond the minimal header.
  static constexpr std::size_t kHeaderSlackBytes = 4096;

  /// Opens `dir`. Errors: NotFound (no directory, no camera.json, no frames at all, or
  /// none in the options' range), Io (unreadable), and camera.json's own parse errors
  /// (InvalidArgument, Truncated, OutOfRange, Unsupported), each prefixed with the path.
  static Result<std::unique_ptr<ReplaySource>> open(Sys& sys, const char* dir, const ReplayOptions& options = {});

  const CameraCalibration& calibration() const override { return calib_; }
  /// The next frame: `frame.rgb` and `frame.depth` view this source's images (valid until
  /// the next call); `frame.number` is the file's frame number; timestampUs is 0 (a
  /// recording has no capture times). Never returns an error Status: bad frames are Skipped.
  Result<SourceState> next(Frame& frame) override;
  const Status& lastSkip() const override { return lastSkip_; }

  /// Starts again from the first frame (no allocation; for benchmarks that loop).
  void rewind() { cursor_ = 0; }
  /// Frame numbers in range that have at least one half, increasing. A frame with one half
  /// missing is listed (next() reports it as Skipped).
  Span<const std::uint32_t> frameNumbers() const { return Span<const std::uint32_t>(numbers_.data(), numbers_.size()); }
  std::size_t frameCount() const { return numbers_.size(); }
  /// "<dir>/truth.jsonl" when that file exists, else "".
  const std::string& truthPath() const { return truthPath_; }
  /// The directory as given to open().
  const std::string& directory() const { return dir_; }
  /// Size of the one file buffer, bytes.
  std::size_t fileBufferBytes() const { return fileBuffer_.size(); }

private:
  ReplaySource() = default;
  // Reads `<dir>/<number><suffix>` into fileBuffer_; fills path_. Returns bytes or Status.
  Status readFile(std::uint32_t number, const char* suffix, std::size_t* bytes);

  Sys* sys_ = nullptr;
  std::string dir_;
  std::string truthPath_;
  CameraCalibration calib_;
  std::vector<std::uint32_t> numbers_;
  std::vector<std::uint8_t> halves_;  // bit 0: colour present, bit 1: depth present
  std::size_t cursor_ = 0;
  std::vector<unsigned char> fileBuffer_;
  Image<Rgb8> color_;
  Image<std::uint16_t> depth_;
  std::vector<char> path_;  // sized once in open(): dir + "/NNNNNN.color.ppm" + NUL
  Status lastSkip_;
};

namespace detail {

/// The half of a frame a file holds.
enum class FrameHalf { Color, Depth };

/// Parses "NNNNNN.color.ppm" / "NNNNNN.depth.pgm" (exactly six digits). False for any other
/// name. Shared by the replay source and the recording writer.
bool parseFrameFileName(const char* name, std::uint32_t* number, FrameHalf* half);

/// "ENOENT", "EACCES", ... for a negative errno from Sys (or "errno N"): static text, no
/// allocation, no locale.
const char* errnoName(int negativeErrno);

}  // namespace detail
}  // namespace cuboid
