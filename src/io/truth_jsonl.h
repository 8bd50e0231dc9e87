// SPDX-License-Identifier: MIT
// truth.jsonl (../shared/RECORDING.md "Ground truth"): one JSON object a line, one a frame.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cuboid/span.h"
#include "cuboid/status.h"

namespace cuboid::io {

struct TruthBrick {
  std::string color;             ///< class name as written
  double center[3] = {0, 0, 0};  ///< top-face centre, depth camera frame, metres
  bool visible = false;
};

struct TruthFrame {
  std::uint32_t frame = 0;
  std::vector<TruthBrick> bricks;
};

/// Parses the whole file. Errors name the line number and the key.
Result<std::vector<TruthFrame>> parseTruthJsonl(ByteSpan bytes);
/// One line of truth.jsonl, with its trailing newline.
std::string writeTruthLine(const TruthFrame& frame);

}  // namespace cuboid::io
