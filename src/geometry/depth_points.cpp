// SPDX-License-Identifier: MIT
// Depth <-> colour registration (intrinsics, extrinsics, Brown-Conrady).
#include "geometry/depth_points.h"

#include <cmath>

namespace cuboid {

void DepthRegistration::configure(const CameraCalibration& calib) {
  calib_ = calib;
  colorToDepth_ = invert(calib.depthToColor);
}

Point3f DepthRegistration::deprojectDepth(int u, int v, std::uint16_t raw) const {
  const float z = static_cast<float>(static_cast<double>(raw) * calib_.depthScaleM);
  const Eigen::Vector3f p = deprojectPixel(calib_.depth, static_cast<float>(u), static_cast<float>(v), z);
  return Point3f{p.x(), p.y(), p.z()};
}

void DepthRegistration::depthPointToColor(const Point3f& p, float* cu, float* cv) const {
  const Eigen::Vector3f c = transformPoint(calib_.depthToColor, Eigen::Vector3f(p.x, p.y, p.z));
  const Eigen::Vector2f px = projectPoint(calib_.color, c);
  *cu = px.x();
  *cv = px.y();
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
