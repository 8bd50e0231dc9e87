// SPDX-License-Identifier: MIT
// Depth <-> colour registration (intrinsics, extrinsics, Brown-Conrady).
#include "geometry/depth_points.h"

#include <cmath>

namespace cuboid {
namespace {

// Colour-frame point -> colour pixel: the second half of depthPointToColor. Shared by it and
// mapRow, so both run the same float operations in the same order (bit-identical results).
struct ColorProjection {
  float fx, fy, ppx, ppy;
  float k[5];
  bool pinhole;
  void apply(float x, float y, float z, float* cu, float* cv) const {
    if (!(z > 0)) {
      *cu = std::nanf("");
      *cv = std::nanf("");
      return;
    }
    // Normalised coordinates, then Brown-Conrady (OpenCV coefficient order k1 k2 p1 p2 k3,
    // as librealsense's rs2_distortion), then the colour intrinsics.
    float xn = x / z, yn = y / z;
    if (!pinhole) {
      const float r2 = xn * xn + yn * yn;
      const float radial = 1 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
      const float xd = xn * radial + 2 * k[2] * xn * yn + k[3] * (r2 + 2 * xn * xn);
      const float yd = yn * radial + k[2] * (r2 + 2 * yn * yn) + 2 * k[3] * xn * yn;
      xn = xd;
      yn = yd;
    }
    *cu = xn * fx + ppx;
    *cv = yn * fy + ppy;
  }
};

// Depth frame -> colour frame (R p + t): the first half of depthPointToColor.
struct RigidTransform {
  float r[9], t[3];
  void apply(const Point3f& p, float* x, float* y, float* z) const {
    *x = r[0] * p.x + r[1] * p.y + r[2] * p.z + t[0];
    *y = r[3] * p.x + r[4] * p.y + r[5] * p.z + t[1];
    *z = r[6] * p.x + r[7] * p.y + r[8] * p.z + t[2];
  }
};

}  // namespace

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
  // Identity only when every float coefficient is exactly 1 or +0: then each row of R p + t
  // is one coordinate plus products and a translation that are all signed zeros. For a
  // finite coordinate c that sum is c when c != 0 and +0 when c is a zero (the last term,
  // t = +0, turns -0 into +0), which is exactly c + 0.0f.
  identityExtrinsics_ = true;
  for (int i = 0; i < 9; ++i) {
    const float want = (i % 4 == 0) ? 1.0f : 0.0f;
    identityExtrinsics_ = identityExtrinsics_ && r_[i] == want && !std::signbit(r_[i]);
  }
  for (int i = 0; i < 3; ++i) identityExtrinsics_ = identityExtrinsics_ && t_[i] == 0 && !std::signbit(t_[i]);
  colTerm_.clear();
  rowTerm_.clear();
  if (depthPinhole_) {
    // The same expressions as deprojectDepth's, evaluated once per column and row.
    for (int u = 0; u < calib.depth.width; ++u) colTerm_.push_back((static_cast<float>(u) - dppx_) / dfx_);
    for (int v = 0; v < calib.depth.height; ++v) rowTerm_.push_back((static_cast<float>(v) - dppy_) / dfy_);
  }
}

Point3f DepthRegistration::deprojectDepth(int u, int v, std::uint16_t raw) const {
  const float z = static_cast<float>(raw) * scale_;
  if (depthPinhole_)
    return Point3f{(static_cast<float>(u) - dppx_) / dfx_ * z, (static_cast<float>(v) - dppy_) / dfy_ * z, z};
  const Eigen::Vector3f p = deprojectPixel(calib_.depth, static_cast<float>(u), static_cast<float>(v), z);
  return Point3f{p.x(), p.y(), p.z()};
}

void DepthRegistration::depthPointToColor(const Point3f& p, float* cu, float* cv) const {
  // Step 1: into the colour frame (R p + t); step 2: project (ColorProjection).
  float x = 0, y = 0, z = 0;
  RigidTransform{{r_[0], r_[1], r_[2], r_[3], r_[4], r_[5], r_[6], r_[7], r_[8]}, {t_[0], t_[1], t_[2]}}.apply(
      p, &x, &y, &z);
  const ColorProjection proj{cfx_, cfy_, cppx_, cppy_, {k_[0], k_[1], k_[2], k_[3], k_[4]}, colorPinhole_};
  proj.apply(x, y, z, cu, cv);
}

void DepthRegistration::deprojectRow(const std::uint16_t* row, int v, int u0, int stride, int count,
                                     Point3f* pts) const {
  if (!depthPinhole_ || colTerm_.empty()) {
    for (int k = 0; k < count; ++k) {
      const int u = u0 + k * stride;
      if (row[u] != 0) pts[k] = deprojectDepth(u, v, row[u]);
    }
    return;
  }
  const float scale = scale_, rowTerm = rowTerm_[static_cast<std::size_t>(v)];
  const float* colTerm = colTerm_.data();
  for (int k = 0; k < count; ++k) {
    const int u = u0 + k * stride;
    if (row[u] == 0) continue;
    const float z = static_cast<float>(row[u]) * scale;
    pts[k] = Point3f{colTerm[u] * z, rowTerm * z, z};
  }
}

void DepthRegistration::mapRow(const std::uint16_t* row, int v, int u0, int stride, int count, Point3f* pts,
                               float* cu, float* cv) const {
  if (!depthPinhole_ || colTerm_.empty()) {
    for (int k = 0; k < count; ++k) {
      const int u = u0 + k * stride;
      if (row[u] == 0) continue;
      pts[k] = deprojectDepth(u, v, row[u]);
      depthPointToColor(pts[k], &cu[k], &cv[k]);
    }
    return;
  }
  // Local copies: the outputs are floats, which the compiler must assume may alias the
  // members, so without them every coefficient would be reloaded for every pixel.
  const ColorProjection proj{cfx_, cfy_, cppx_, cppy_, {k_[0], k_[1], k_[2], k_[3], k_[4]}, colorPinhole_};
  const float scale = scale_, rowTerm = rowTerm_[static_cast<std::size_t>(v)];
  const float* colTerm = colTerm_.data();
  // One loop for both extrinsics; `toColor` moves a depth point into the colour frame.
  auto mapAll = [&](auto toColor) {
    for (int k = 0; k < count; ++k) {
      const int u = u0 + k * stride;
      if (row[u] == 0) continue;
      const float z = static_cast<float>(row[u]) * scale;
      const Point3f p{colTerm[u] * z, rowTerm * z, z};
      pts[k] = p;
      float x = 0, y = 0, zc = 0;
      toColor(p, &x, &y, &zc);
      proj.apply(x, y, zc, &cu[k], &cv[k]);
    }
  };
  if (identityExtrinsics_) {
    // R p + t for R = I, t = +0, exactly (see configure; deprojected points are finite).
    mapAll([](const Point3f& p, float* x, float* y, float* zc) {
      *x = p.x + 0.0f;
      *y = p.y + 0.0f;
      *zc = p.z + 0.0f;
    });
    return;
  }
  const RigidTransform rt{{r_[0], r_[1], r_[2], r_[3], r_[4], r_[5], r_[6], r_[7], r_[8]}, {t_[0], t_[1], t_[2]}};
  mapAll([&rt](const Point3f& p, float* x, float* y, float* zc) { rt.apply(p, x, y, zc); });
}

// Only on the set-up-like path (a dozen corners per ROI), so the double-precision
// calibration functions of camera.h are used as they are.
void DepthRegistration::colorPixelToDepth(float u, float v, float zColor, float* du, float* dv) const {
  // Undistort through the colour model, lift to 3-D, move into the depth frame, project.
  const Eigen::Vector3f c = deprojectPixel(calib_.color, u, v, zColor);
  const Eigen::Vector3f d = transformPoint(colorToDepth_, c);
  const Eigen::Vector2f px = projectPoint(calib_.depth, d);
  *du = px.x();
  *dv = px.y();
}

PixelBox DepthRegistration::colorRoiToDepthBox(const int roi[4], float zMinM, float zMaxM) const {
  // Step 1: a colour pixel is a ray; in depth it is a segment between the images of its
  // nearest and farthest scene points. The union of the segments of the box's corners and
  // edge midpoints bounds the depth pixels that can see the box.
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
  // Step 2: clip to the depth image; a box entirely outside stays empty.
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
