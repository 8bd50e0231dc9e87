// SPDX-License-Identifier: MIT
// Camera calibration (the contents of camera.json) and the pixel <-> point maths.
#pragma once

#include <Eigen/Core>

#include "cuboid/status.h"

namespace cuboid {

/// Lens model, named as librealsense's rs2_distortion.
enum class DistortionModel {
  None,          ///< pinhole, coefficients ignored
  BrownConrady,  ///< k1 k2 p1 p2 k3 applied when projecting a point to a pixel
};

/// Intrinsics of one stream, as librealsense's rs2_intrinsics. Pixel (u, v) with integer
/// values is a pixel centre: x = (u - ppx) / fx * z, y = (v - ppy) / fy * z.
struct Intrinsics {
  int width = 0;   ///< pixels
  int height = 0;  ///< pixels
  double fx = 0, fy = 0;    ///< focal lengths, pixels (> 0)
  double ppx = 0, ppy = 0;  ///< principal point, pixels
  DistortionModel model = DistortionModel::None;
  double coeffs[5] = {0, 0, 0, 0, 0};  ///< k1 k2 p1 p2 k3
};

/// A rigid transform p' = R p + t, R row-major, t in metres.
struct Extrinsics {
  double rotation[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double translation[3] = {0, 0, 0};
};

/// Everything camera.json holds (../shared/RECORDING.md).
struct CameraCalibration {
  double depthScaleM = 0.001;  ///< metres per Z16 unit
  Intrinsics depth;
  Intrinsics color;
  Extrinsics depthToColor;  ///< depth camera frame -> colour camera frame
};

/// Checks that the calibration is usable: positive finite sizes, focal lengths and
/// depth scale, finite principal points and coefficients, and a rotation that is
/// orthonormal with determinant +1 (to 1e-3). The message names the offending field,
/// e.g. "depth.fx is nan".
Status validateCalibration(const CameraCalibration& calib);

/// Pixel (u, v) at depth z (metres, along the optical axis) -> point in that camera's
/// frame. Honours BrownConrady by iterative undistortion (a few fixed iterations).
Eigen::Vector3f deprojectPixel(const Intrinsics& intr, float u, float v, float z);

/// Point in a camera's frame -> pixel (u, v). Points with z <= 0 give NaN.
Eigen::Vector2f projectPoint(const Intrinsics& intr, const Eigen::Vector3f& p);

/// Applies an extrinsic transform.
Eigen::Vector3f transformPoint(const Extrinsics& e, const Eigen::Vector3f& p);

/// The inverse transform (R^T, -R^T t).
Extrinsics invert(const Extrinsics& e);

}  // namespace cuboid
