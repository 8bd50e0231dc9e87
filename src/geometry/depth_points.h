// SPDX-License-Identifier: MIT
// Registration between the depth and colour images: deprojection and ROI mapping.
#pragma once

#include <cstdint>
#include <vector>

#include "cuboid/camera.h"
#include "geometry/ransac_plane.h"

namespace cuboid {

/// An inclusive pixel box x0 <= x <= x1, y0 <= y <= y1.
struct PixelBox {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  bool empty() const { return x1 < x0 || y1 < y0; }
};

/// Maps between the depth and colour images with both intrinsics AND the depth->colour
/// extrinsics, honouring the colour camera's Brown-Conrady coefficients (librealsense's
/// rs2_project_color_pixel_to_depth_pixel does the same search along the ray). The
/// shortcut K_depth * K_colour^-1 ignores the ~15 mm baseline between the sensors
/// (../shared/D435.md sec. 6), which is 12 px at 0.5 m for f = 418 px.
class DepthRegistration {
public:
  void configure(const CameraCalibration& calib);
  const CameraCalibration& calibration() const { return calib_; }

  /// Depth pixel (u, v) with raw Z16 value -> point in the depth frame, metres.
  Point3f deprojectDepth(int u, int v, std::uint16_t raw) const;
  /// Point in the depth frame -> colour pixel (NaN when behind the colour camera).
  void depthPointToColor(const Point3f& p, float* cu, float* cv) const;
  /// depthPointToColor for p[k], k < count (bit-identical): (cu[k], cv[k]). Four points a
  /// step in vector registers.
  void depthPointsToColor(const Point3f* p, int count, float* cu, float* cv) const;
  /// deprojectDepth for the pixels (u0 + k * stride, v), k < count, of depth image row `row`
  /// at once: pts[k] for every non-zero raw value (bit-identical), the others untouched.
  void deprojectRow(const std::uint16_t* row, int v, int u0, int stride, int count, Point3f* pts) const;
  /// deprojectRow's points of those pixels whose depth z satisfies 0 < z <= maxZ, one after
  /// the other into out[0 ..] (bit-identical, in pixel order), at most `cap` of them; returns
  /// how many.
  std::size_t deprojectRowInRange(const std::uint16_t* row, int v, int u0, int stride, int count, float maxZ,
                                  Point3f* out, std::size_t cap) const;
  /// Where mapRow writes: entry k of each array is pixel k of the row (structure of arrays,
  /// so four pixels are stored with one vector store per array).
  struct RowOut {
    float* x;
    float* y;
    float* z;
    float* cu;
    float* cv;
  };
  /// One row of an ROI grid at once: the depth pixels (u0 + k * stride, v), k < count, of
  /// depth image row `row`. For every k whose raw value is non-zero, the point (x[k], y[k],
  /// z[k]) and the colour pixel (cu[k], cv[k]) are bit for bit what deprojectDepth and
  /// depthPointToColor give for that pixel; entries of zero depth are unspecified. Cheaper
  /// per pixel: the per-column and per-row terms of the deprojection come from tables, four
  /// pixels are mapped at a time in vector registers, and exactly identity extrinsics skip
  /// the rotation. The pixels must lie in the image.
  /// `cols` (optional): columnTerms() of the same u0, stride and count, so that rows of one
  /// grid do not gather them again (the results are the same bits either way).
  void mapRow(const std::uint16_t* row, int v, int u0, int stride, int count, const RowOut& out,
              const float* cols = nullptr) const;
  /// The column factor (u - ppx) / fx of deprojectDepth for the pixels u0 + k * stride,
  /// k < count, into cols[k] (for mapRow). A depth model with distortion has none: nothing
  /// is written, and mapRow does not read them.
  void columnTerms(int u0, int stride, int count, float* cols) const;
  /// Colour pixel (u, v) seen at depth z (colour frame) -> depth pixel.
  void colorPixelToDepth(float u, float v, float zColor, float* du, float* dv) const;

  /// The depth pixels that can see colour box `roi` (inclusive) for any scene depth in
  /// [zMinM, zMaxM]: the bounding box of the ROI corners and edge midpoints projected at
  /// both depths, clipped to the depth image. Empty when the ROI is empty or off-image.
  PixelBox colorRoiToDepthBox(const int roi[4], float zMinM, float zMaxM) const;

private:
  // A point in the colour camera frame -> depth pixel (the second half of colorPixelToDepth).
  void colorPointToDepth(const Eigen::Vector3f& c, float* du, float* dv) const;

  CameraCalibration calib_;
  Extrinsics colorToDepth_;
  // Float copies for the per-pixel paths (the same formulas as camera.h, in float, so a
  // point costs a few dozen flops instead of double conversions and calls).
  float r_[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, t_[3] = {0, 0, 0};
  float dfx_ = 1, dfy_ = 1, dppx_ = 0, dppy_ = 0, scale_ = 0.001f;
  float cfx_ = 1, cfy_ = 1, cppx_ = 0, cppy_ = 0, k_[5] = {0, 0, 0, 0, 0};
  bool depthPinhole_ = true, colorPinhole_ = true;
  // R = I and t = 0 exactly (as floats, +0 only): R p + t is then p + 0 (see mapRow).
  bool identityExtrinsics_ = false;
  // Pinhole depth: (u - ppx) / fx per column and (v - ppy) / fy per row, the first factor
  // of deprojectDepth's x and y (sized in configure()).
  std::vector<float> colTerm_, rowTerm_;
};

}  // namespace cuboid
