// SPDX-License-Identifier: MIT
// The detector's JSON Lines output (../shared/RECORDING.md "Detections").
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "cuboid/detection.h"
#include "cuboid/span.h"
#include "cuboid/status.h"

namespace cuboid::io {

/// Fixed decimals of each printed field, so the text is identical on every platform for
/// identical floats (std::to_chars, no locale): metres to 0.1 mm, pixels to 0.01 px,
/// radians to 1e-4, score to 1e-3, milliseconds to 1 us. -0 prints as 0.
constexpr int kCenterDecimals = 4;
constexpr int kPixelDecimals = 2;
constexpr int kSizeDecimals = 4;
constexpr int kYawDecimals = 4;
constexpr int kHeightDecimals = 4;
constexpr int kScoreDecimals = 3;
constexpr int kMsDecimals = 3;

/// Longest class name the size bound below assumes (longer names are printed, they just
/// count against the buffer).
constexpr std::size_t kMaxClassNameBytes = 32;

/// Bytes a detection line can need for `maxDetections` and `maxRegions`, all counters
/// non-zero, class names of at most kMaxClassNameBytes plain characters, and every number
/// at its widest (a number too wide for its 40-byte field is printed as null).
constexpr std::size_t detectionLineCapacity(std::size_t maxDetections, std::size_t maxRegions) {
  // Per detection: keys and punctuation ~130 bytes + name + 11 numbers of <= 40 bytes.
  // Per region: ~30 bytes + name + 4 ints of <= 11 bytes. Stats: <= 64 bytes a counter.
  return 128 + maxDetections * (140 + kMaxClassNameBytes + 11 * 40) +
         maxRegions * (40 + kMaxClassNameBytes + 4 * 11) + static_cast<std::size_t>(Counter::kCount) * 64;
}

/// Enough for the default capacities (Capacities::maxDetections 32, maxRegions 64).
constexpr std::size_t kMaxDetectionLine = 32768;
static_assert(detectionLineCapacity(32, 64) <= kMaxDetectionLine, "kMaxDetectionLine too small for the defaults");

/// Formats one frame as one JSON line (with '\n') into `out`, without allocating:
///   {"frame": 0, "ms": 0.840, "detections": [{"color": "red", "center": [x, y, z],
///    "pixel": [u, v], "size": [l, w], "yaw": r, "height": h, "score": s}],
///    "regions": [{"color": "blue", "bbox": [x0, y0, x1, y1]}], "stats": {"candidates": 3}}
/// with the decimals above. `classNames[classId]` gives each colour ("unknown" when the id
/// is outside classNames). `stats` holds the non-zero counters by counterName(), in Counter
/// order, and is always present (possibly {}). Non-finite numbers print as null. Returns
/// the bytes written, or 0 when `out` is too small (kMaxDetectionLine is always enough for
/// the default capacities; see detectionLineCapacity()).
std::size_t formatDetectionLine(const FrameResult& result, Span<const char* const> classNames,
                                MutableByteSpan out);

/// A detection line read back (for eval, compare and tests). Optional numbers that are
/// absent or null read as NaN.
struct ParsedDetection {
  std::string color;
  double center[3] = {0, 0, 0};  ///< metres, depth camera frame
  double pixel[2] = {0, 0};      ///< colour pixels
  double size[2] = {0, 0};       ///< metres
  double yaw = 0, height = 0, score = 0;
};
struct ParsedRegion {
  std::string color;
  int bbox[4] = {0, 0, 0, 0};  ///< x0 y0 x1 y1, colour pixels, inclusive
};
struct ParsedFrame {
  std::uint32_t frame = 0;
  double ms = 0;  ///< NaN when absent
  std::vector<ParsedDetection> detections;
  std::vector<ParsedRegion> regions;
  std::vector<std::pair<std::string, double>> stats;  ///< in file order
};

/// Parses one line. `frame`, `detections[].color` and `detections[].center` are required;
/// `detections` and `regions` may be absent (empty). Errors name the key path and
/// "line <lineNumber>, column C".
Result<ParsedFrame> parseDetectionLine(ByteSpan line, int lineNumber = 1);

/// Parses a whole detect output (blank lines skipped); errors name the line.
Result<std::vector<ParsedFrame>> parseDetectionJsonl(ByteSpan bytes);

}  // namespace cuboid::io
