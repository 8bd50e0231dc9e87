// SPDX-License-Identifier: MIT
// Depth <-> colour registration (intrinsics, extrinsics, Brown-Conrady).
#include "geometry/depth_points.h"

#include <cmath>

namespace cuboid {

void DepthRegistration::configure(const CameraCalibration& calib) {
  calib_ = calib;
  colorToDepth_ = invert(calib.depthToColor);
  for (int i = 0; i < 9; ++i) r_[i] = static_cast<float>(calib.depthToColor.rotation[i]);
  for (int i = 0; i < 3; ++i) t_[i] = static_cast<float>(calib.depthToColor.translation[i]);
  scale_ = static_cast<float>(calib.depthScaleM);
  dfx_ = static_cast<float>(calib.depth.fx);
  dfy_ = static_cast<float>(calib.depth.fy);
  dppx_ = static_cast<float>(calib.depth.ppx);
  dppy_ = static_cast<float>(calib.depth.ppy);
  cfx_ = static_cast<float>(calib.color.fx);
  cfy_ = static_cast<float>(calib.color.fy);
  cppx_ = static_cast<float>(calib.color.ppx);
  cppy_ = static_cast<float>(calib.color.ppy);
  for (int i = 0; i < 5; ++i) k_[i] = static_cast<float>(calib.color.coeffs[i]);
  // A Brown-Conrady model with all-zero coefficients is a pinhole (D435 depth streams
  // report BrownConrady with zeros; D435.md sec. 6).
  bool depthZero = true;
  for (double c : calib.depth.coeffs) depthZero = depthZero && c == 0;
  depthPinhole_ = calib.depth.model == DistortionModel::None || depthZero;
  colorPinhole_ = calib.color.model == DistortionModel::None;
}

Point3f DepthRegistration::deprojectDepth(int u, int v, std::uint16_t raw) const {
  const float z = static_cast<float>(raw) * scale_;
  if (depthPinhole_)
    return Point3f{(static_cast<float>(u) - dppx_) / dfx_ * z, (static_cast<float>(v) - dppy_) / dfy_ * z, z};
  const Eigen::Vector3f p = deprojectPixel(calib_.depth, static_cast<float>(u), static_cast<float>(v), z);
  return Point3f{p.x(), p.y(), p.z()};
}

void DepthRegistration::depthPointToColor(const Point3f& p, float* cu, float* cv) const {
  // Step 1: into the colour frame (R p + t).
  const float x = r_[0] * p.x + r_[1] * p.y + r_[2] * p.z + t_[0];
  const float y = r_[3] * p.x + r_[4] * p.y + r_[5] * p.z + t_[1];
  const float z = r_[6] * p.x + r_[7] * p.y + r_[8] * p.z + t_[2];
  if (!(z > 0)) {
    *cu = std::nanf("");
    *cv = std::nanf("");
    return;
  }
  // Step 2: normalised coordinates, then Brown-Conrady (OpenCV coefficient order
  // k1 k2 p1 p2 k3, as librealsense's rs2_distortion), then the colour intrinsics.
  float xn = x / z, yn = y / z;
  if (!colorPinhole_) {
    const float r2 = xn * xn + yn * yn;
    const float radial = 1 + r2 * (k_[0] + r2 * (k_[1] + r2 * k_[4]));
    const float xd = xn * radial + 2 * k_[2] * xn * yn + k_[3] * (r2 + 2 * xn * xn);
    const float yd = yn * radial + k_[2] * (r2 + 2 * yn * yn) + 2 * k_[3] * xn * yn;
    xn = xd;
    yn = yd;
  }
  *cu = xn * cfx_ + cppx_;
  *cv = yn * cfy_ + cppy_;
}

void DepthRegistration::colorPixelToDepth(float u, float v, float zColor, float* du, float* dv) const {
  // Undistort through the colour model, lift to 3-D, move into the depth frame, project.
  const Eigen::Vector3f c = deprojectPixel(calib_.color, u, v, zColor);
  const Eigen::Vector3f d = transformPoint(colorToDepth_, c);
  const Eigen::Vector2f px = projectPoint(calib_.depth, d);
  *du = px.x();
  *dv = px.y();
}

PixelBox DepthRegistration::colorRoiToDepthBox(const int roi[4], float zMinM, float zMaxM) const {
  PixelBox out;
  if (roi[2] < roi[0] || roi[3] < roi[1]) return out;
  // Pixel edges (-0.5 .. +0.5 around centres) so a one-pixel ROI still maps to an area.
  const float xs[3] = {static_cast<float>(roi[0]) - 0.5f, 0.5f * static_cast<float>(roi[0] + roi[2]),
                       static_cast<float>(roi[2]) + 0.5f};
  const float ys[3] = {static_cast<float>(roi[1]) - 0.5f, 0.5f * static_cast<float>(roi[1] + roi[3]),
                       static_cast<float>(roi[3]) + 0.5f};
  const float zs[2] = {zMinM > 0.05f ? zMinM : 0.05f, zMaxM};
  float minU = 1e9f, minV = 1e9f, maxU = -1e9f, maxV = -1e9f;
  bool any = false;
  for (float z : zs) {
    for (float y : ys) {
      for (float x : xs) {
        float du = 0, dv = 0;
        colorPixelToDepth(x, y, z, &du, &dv);
        if (!std::isfinite(du) || !std::isfinite(dv)) continue;
        any = true;
        minU = du < minU ? du : minU;
        maxU = du > maxU ? du : maxU;
        minV = dv < minV ? dv : minV;
        maxV = dv > maxV ? dv : maxV;
      }
    }
  }
  if (!any) return out;
  const float w = static_cast<float>(calib_.depth.width - 1), h = static_cast<float>(calib_.depth.height - 1);
  // One pixel of slack for distortion between the sampled edge points.
  minU = std::floor(minU - 1.0f);
  minV = std::floor(minV - 1.0f);
  maxU = std::ceil(maxU + 1.0f);
  maxV = std::ceil(maxV + 1.0f);
  if (maxU < 0 || maxV < 0 || minU > w || minV > h) return out;
  out.x0 = static_cast<int>(minU < 0 ? 0 : minU);
  out.y0 = static_cast<int>(minV < 0 ? 0 : minV);
  out.x1 = static_cast<int>(maxU > w ? w : maxU);
  out.y1 = static_cast<int>(maxV > h ? h : maxV);
  return out;
}

}  // namespace cuboid
