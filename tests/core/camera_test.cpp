// SPDX-License-Identifier: MIT
// Calibration validation and projection maths.
#include "cuboid/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace cuboid {
namespace {

CameraCalibration d435Like() {
  // The example of ../shared/RECORDING.md.
  CameraCalibration c;
  c.depthScaleM = 0.001;
  c.depth = {848, 480, 423.5, 423.5, 421.6, 240.3, DistortionModel::None, {0, 0, 0, 0, 0}};
  c.color = {640, 360, 461.9, 461.6, 320.4, 179.2, DistortionModel::BrownConrady, {0, 0, 0, 0, 0}};
  c.depthToColor.translation[0] = 0.0149;
  c.depthToColor.translation[1] = 0.0003;
  c.depthToColor.translation[2] = 0.0002;
  return c;
}

TEST(Calibration, ExampleIsValid) { EXPECT_TRUE(validateCalibration(d435Like()).isOk()); }

TEST(Calibration, NanFocalLengthIsNamed) {
  CameraCalibration c = d435Like();
  c.depth.fx = std::numeric_limits<double>::quiet_NaN();
  Status s = validateCalibration(c);
  EXPECT_FALSE(s.isOk());
  EXPECT_NE(std::string(s.message()).find("depth.fx is nan"), std::string::npos) << s.message();
}

TEST(Calibration, NonPositiveFocalLengthIsNamed) {
  CameraCalibration c = d435Like();
  c.color.fy = -1;
  Status s = validateCalibration(c);
  EXPECT_NE(std::string(s.message()).find("color.fy"), std::string::npos) << s.message();
}

TEST(Calibration, NonRotationIsRejected) {
  CameraCalibration c = d435Like();
  c.depthToColor.rotation[0] = 2;
  Status s = validateCalibration(c);
  EXPECT_NE(std::string(s.message()).find("not a rotation"), std::string::npos) << s.message();
  CameraCalibration m = d435Like();
  m.depthToColor.rotation[0] = -1;  // a reflection: orthonormal, det -1
  Status r = validateCalibration(m);
  EXPECT_NE(std::string(r.message()).find("determinant"), std::string::npos) << r.message();
}

TEST(Calibration, BadDepthScaleIsNamed) {
  CameraCalibration c = d435Like();
  c.depthScaleM = 0;
  EXPECT_NE(std::string(validateCalibration(c).message()).find("depth_scale"), std::string::npos);
}

TEST(Projection, PinholeRoundTrip) {
  const Intrinsics in = d435Like().depth;
  const Eigen::Vector3f p = deprojectPixel(in, 100.25f, 300.5f, 2.5f);
  const Eigen::Vector2f uv = projectPoint(in, p);
  EXPECT_NEAR(uv.x(), 100.25f, 1e-3f);
  EXPECT_NEAR(uv.y(), 300.5f, 1e-3f);
  EXPECT_FLOAT_EQ(p.z(), 2.5f);
}

TEST(Projection, PrincipalPointIsOnAxis) {
  const Intrinsics in = d435Like().depth;
  const Eigen::Vector3f p = deprojectPixel(in, static_cast<float>(in.ppx), static_cast<float>(in.ppy), 1.0f);
  EXPECT_NEAR(p.x(), 0.f, 1e-6f);
  EXPECT_NEAR(p.y(), 0.f, 1e-6f);
}

TEST(Projection, BrownConradyRoundTrip) {
  Intrinsics in = d435Like().color;
  in.coeffs[0] = 0.12;
  in.coeffs[1] = -0.25;
  in.coeffs[2] = 0.001;
  in.coeffs[3] = -0.0015;
  in.coeffs[4] = 0.08;
  for (float u : {10.f, 320.f, 600.f}) {
    for (float v : {15.f, 180.f, 350.f}) {
      const Eigen::Vector2f uv = projectPoint(in, deprojectPixel(in, u, v, 3.0f));
      EXPECT_NEAR(uv.x(), u, 0.01f);
      EXPECT_NEAR(uv.y(), v, 0.01f);
    }
  }
  // Distortion moves off-centre points: the model is really applied.
  Intrinsics pin = in;
  pin.model = DistortionModel::None;
  const Eigen::Vector3f p(0.4f, 0.2f, 1.0f);
  EXPECT_GT((projectPoint(in, p) - projectPoint(pin, p)).norm(), 1.0f);
}

TEST(Projection, BehindCameraIsNan) {
  const Eigen::Vector2f uv = projectPoint(d435Like().depth, Eigen::Vector3f(0, 0, -1));
  EXPECT_TRUE(std::isnan(uv.x()));
}

TEST(Extrinsics, InverseUndoesTransform) {
  Extrinsics e;
  const double a = 0.3;
  e.rotation[0] = std::cos(a);
  e.rotation[1] = -std::sin(a);
  e.rotation[3] = std::sin(a);
  e.rotation[4] = std::cos(a);
  e.translation[0] = 0.015;
  e.translation[2] = -0.2;
  const Eigen::Vector3f p(0.1f, -0.4f, 2.0f);
  const Eigen::Vector3f q = transformPoint(invert(e), transformPoint(e, p));
  EXPECT_NEAR((q - p).norm(), 0.f, 1e-5f);
  // Row-major: first output row is (cos, -sin, 0) . p + t0.
  const Eigen::Vector3f r = transformPoint(e, Eigen::Vector3f(1, 0, 0));
  EXPECT_NEAR(r.y(), std::sin(a), 1e-6);
}

}  // namespace
}  // namespace cuboid
