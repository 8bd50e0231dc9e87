// SPDX-License-Identifier: MIT
// Detector: colour candidates verified by depth geometry -> brick top faces. The public API.
#pragma once

#include <memory>

#include "cuboid/camera.h"
#include "cuboid/config.h"
#include "cuboid/detection.h"
#include "cuboid/frame.h"
#include "cuboid/status.h"

namespace cuboid {

/// Created once from a configuration and the calibration; every buffer is sized there.
/// process() then runs again and again with no heap allocation and a deterministic result
/// (same frames, same config -> same output, on every platform).
class Detector {
public:
  /// Validates config and calibration (errors name the key or field) and sizes all memory.
  static Result<std::unique_ptr<Detector>> create(const Config& config, const CameraCalibration& calib);
  virtual ~Detector() = default;

  /// Detects bricks in one frame. The frame's images must have the calibration's sizes
  /// (else the result is empty and stats say so). The returned spans stay valid until the
  /// next call. Never allocates, never throws.
  virtual FrameResult process(const Frame& frame) = 0;

  virtual const Config& config() const = 0;
  virtual const CameraCalibration& calibration() const = 0;
  /// Class names in classId order, for the output writer.
  virtual Span<const char* const> classNames() const = 0;
};

}  // namespace cuboid
