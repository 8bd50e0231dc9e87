// SPDX-License-Identifier: MIT
// Calibration checks and pinhole/Brown-Conrady projection.
#include "cuboid/camera.h"

#include <Eigen/LU>
#include <cmath>

namespace cuboid {
namespace {

Status validateIntrinsics(const Intrinsics& in, const char* name) {
  if (in.width <= 0 || in.height <= 0)
    return Status::error(Errc::InvalidArgument, "%s size %dx%d is not positive", name, in.width, in.height);
  const struct {
    const char* field;
    double value;
    bool positive;
  } fields[] = {{"fx", in.fx, true}, {"fy", in.fy, true}, {"ppx", in.ppx, false}, {"ppy", in.ppy, false}};
  for (const auto& f : fields) {
    if (!std::isfinite(f.value))
      return Status::error(Errc::InvalidArgument, "%s.%s is %s", name, f.field, std::isnan(f.value) ? "nan" : "infinite");
    if (f.positive && f.value <= 0)
      return Status::error(Errc::InvalidArgument, "%s.%s = %g is not positive", name, f.field, f.value);
  }
  for (int i = 0; i < 5; ++i) {
    if (!std::isfinite(in.coeffs[i]))
      return Status::error(Errc::InvalidArgument, "%s.coeffs[%d] is not finite", name, i);
  }
  return Status::ok();
}

}  // namespace

Status validateCalibration(const CameraCalibration& c) {
  if (!std::isfinite(c.depthScaleM) || c.depthScaleM <= 0)
    return Status::error(Errc::InvalidArgument, "depth_scale = %g is not a positive finite number", c.depthScaleM);
  CUBOID_TRY(validateIntrinsics(c.depth, "depth"));
  CUBOID_TRY(validateIntrinsics(c.color, "color"));
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(c.depthToColor.rotation[i]))
      return Status::error(Errc::InvalidArgument, "depth_to_color.rotation[%d] is not finite", i);
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(c.depthToColor.translation[i]))
      return Status::error(Errc::InvalidArgument, "depth_to_color.translation[%d] is not finite", i);
  }
  // A rotation has R R^T = I and det R = +1; 1e-3 allows for float32 tables.
  const Eigen::Matrix3d r = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(c.depthToColor.rotation);
  const double orthoError = (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthoError > 1e-3)
    return Status::error(Errc::InvalidArgument,
                         "depth_to_color.rotation is not a rotation (|R R^T - I| = %.3g)", orthoError);
  const double det = r.determinant();
  if (std::fabs(det - 1.0) > 1e-3)
    return Status::error(Errc::InvalidArgument, "depth_to_color.rotation has determinant %.4g, not +1", det);
  return Status::ok();
}

Eigen::Vector3f deprojectPixel(const Intrinsics& in, float u, float v, float z) {
  float x = static_cast<float>((static_cast<double>(u) - in.ppx) / in.fx);
  float y = static_cast<float>((static_cast<double>(v) - in.ppy) / in.fy);
  if (in.model == DistortionModel::BrownConrady) {
    // Invert the forward model by fixed-point iteration (as OpenCV's undistortPoints);
    // ten rounds converge far below a pixel for the D435's mild distortion.
    const auto k1 = static_cast<float>(in.coeffs[0]), k2 = static_cast<float>(in.coeffs[1]);
    const auto p1 = static_cast<float>(in.coeffs[2]), p2 = static_cast<float>(in.coeffs[3]);
    const auto k3 = static_cast<float>(in.coeffs[4]);
    const float xd = x, yd = y;
    for (int i = 0; i < 10; ++i) {
      const float r2 = x * x + y * y;
      const float radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
      const float dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
      const float dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
      x = (xd - dx) / radial;
      y = (yd - dy) / radial;
    }
  }
  return {x * z, y * z, z};
}

Eigen::Vector2f projectPoint(const Intrinsics& in, const Eigen::Vector3f& p) {
  if (!(p.z() > 0)) return {std::nanf(""), std::nanf("")};
  float x = p.x() / p.z();
  float y = p.y() / p.z();
  if (in.model == DistortionModel::BrownConrady) {
    // Standard Brown-Conrady (OpenCV's order of coefficients, as librealsense's).
    const auto k1 = static_cast<float>(in.coeffs[0]), k2 = static_cast<float>(in.coeffs[1]);
    const auto p1 = static_cast<float>(in.coeffs[2]), p2 = static_cast<float>(in.coeffs[3]);
    const auto k3 = static_cast<float>(in.coeffs[4]);
    const float r2 = x * x + y * y;
    const float radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const float xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const float yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    x = xd;
    y = yd;
  }
  return {static_cast<float>(static_cast<double>(x) * in.fx + in.ppx),
          static_cast<float>(static_cast<double>(y) * in.fy + in.ppy)};
}

Eigen::Vector3f transformPoint(const Extrinsics& e, const Eigen::Vector3f& p) {
  const double* r = e.rotation;
  const double* t = e.translation;
  const double x = p.x(), y = p.y(), z = p.z();
  return {static_cast<float>(r[0] * x + r[1] * y + r[2] * z + t[0]),
          static_cast<float>(r[3] * x + r[4] * y + r[5] * z + t[1]),
          static_cast<float>(r[6] * x + r[7] * y + r[8] * z + t[2])};
}

Extrinsics invert(const Extrinsics& e) {
  Extrinsics out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.rotation[i * 3 + j] = e.rotation[j * 3 + i];
  for (int i = 0; i < 3; ++i) {
    out.translation[i] = -(out.rotation[i * 3 + 0] * e.translation[0] + out.rotation[i * 3 + 1] * e.translation[1] +
                           out.rotation[i * 3 + 2] * e.translation[2]);
  }
  return out;
}

}  // namespace cuboid
