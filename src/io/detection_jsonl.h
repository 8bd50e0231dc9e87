// SPDX-License-Identifier: MIT
// The detector's JSON Lines output (../shared/RECORDING.md "Detections").
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "cuboid/detection.h"
#include "cuboid/span.h"
#include "cuboid/status.h"

namespace cuboid::io {

/// Formats one frame as one JSON line (with '\n') into `out`, without allocating.
/// `classNames[classId]` gives each colour. Zero stats counters are left out. Returns the
/// bytes written, or 0 when `out` is too small (kMaxDetectionLine is always enough for the
/// default capacities).
std::size_t formatDetectionLine(const FrameResult& result, Span<const char* const> classNames,
                                MutableByteSpan out);

/// A detection line read back (for eval, compare and tests).
struct ParsedDetection {
  std::string color;
  double center[3] = {0, 0, 0};
  double pixel[2] = {0, 0};
  double size[2] = {0, 0};
  double yaw = 0, height = 0, score = 0;
};
struct ParsedRegion {
  std::string color;
  int bbox[4] = {0, 0, 0, 0};
};
struct ParsedFrame {
  std::uint32_t frame = 0;
  double ms = 0;
  std::vector<ParsedDetection> detections;
  std::vector<ParsedRegion> regions;
  std::vector<std::pair<std::string, double>> stats;
};

/// Parses one line. `frame`, `detections[].color` and `detections[].center` are required.
Result<ParsedFrame> parseDetectionLine(ByteSpan line);

}  // namespace cuboid::io
