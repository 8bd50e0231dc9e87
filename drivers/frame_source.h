// SPDX-License-Identifier: MIT
// FrameSource: where frames come from (a recording on disk, a live D435), one interface.
#pragma once

#include "cuboid/camera.h"
#include "cuboid/frame.h"
#include "cuboid/status.h"

namespace cuboid {

/// What one call of FrameSource::next() produced.
enum class SourceState {
  Frame,    ///< `frame` holds a new frame, valid until the next call
  Skipped,  ///< a bad or half-missing frame was skipped; lastSkip() says why; call again
  End,      ///< no more frames
};

/// A source of frames. Buffers are sized in open(); next() does not allocate.
class FrameSource {
public:
  virtual ~FrameSource() = default;
  /// The calibration of the frames (valid after a successful open()).
  virtual const CameraCalibration& calibration() const = 0;
  /// The next frame. An error Status means the source cannot go on at all.
  virtual Result<SourceState> next(Frame& frame) = 0;
  /// Why the last Skipped happened (names the file or buffer and the problem).
  virtual const Status& lastSkip() const = 0;
};

}  // namespace cuboid
