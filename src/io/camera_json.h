// SPDX-License-Identifier: MIT
// camera.json (../shared/RECORDING.md) <-> CameraCalibration.
#pragma once

#include <string>

#include "cuboid/camera.h"
#include "cuboid/span.h"
#include "cuboid/status.h"

namespace cuboid::io {

/// Parses and validates camera.json. Unknown keys are ignored; a missing or mistyped key
/// is an error naming it ("missing key \"depth.fx\""); values are checked by
/// validateCalibration(). Errors carry the line where the problem is when it has one.
Result<CameraCalibration> parseCameraJson(ByteSpan bytes);

/// Writes camera.json text. Numbers are written so that parse(write(c)) == c exactly and
/// write(parse(write(c))) is byte-identical.
std::string writeCameraJson(const CameraCalibration& calib);

}  // namespace cuboid::io
