// SPDX-License-Identifier: MIT
// Depth <-> colour registration: our mapping against the K_depth * K_colour^-1 shortcut.
#include "geometry/depth_points.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "geometry/geometry_stage.h"
#include "synthetic_depth.h"

namespace cuboid {
namespace {

// A float's bit pattern: equal results are compared bit for bit (NaN included).
std::uint32_t bits(float f) {
  std::uint32_t b = 0;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

// The shortcut of the original method: colour pixel -> depth pixel by the two intrinsic
// matrices only, as if both cameras sat at the same point.
void shortcut(const CameraCalibration& c, float u, float v, float* du, float* dv) {
  *du = static_cast<float>((static_cast<double>(u) - c.color.ppx) / c.color.fx * c.depth.fx + c.depth.ppx);
  *dv = static_cast<float>((static_cast<double>(v) - c.color.ppy) / c.color.fy * c.depth.fy + c.depth.ppy);
}

TEST(Registration, RoundTripWithDistortion) {
  const CameraCalibration calib = test::d435Calibration(true);
  DepthRegistration reg;
  reg.configure(calib);
  for (float z : {0.5f, 1.5f, 4.0f}) {
    for (int v = 20; v < 480; v += 110) {
      for (int u = 30; u < 848; u += 160) {
        const Point3f p = reg.deprojectDepth(u, v, static_cast<std::uint16_t>(z * 1000));
        float cu = 0, cv = 0;
        reg.depthPointToColor(p, &cu, &cv);
        if (cu < 0 || cv < 0 || cu > 639 || cv > 359) continue;
        // Back: the colour pixel at the point's colour-frame depth lands on (u, v).
        const Eigen::Vector3f pc = transformPoint(calib.depthToColor, Eigen::Vector3f(p.x, p.y, p.z));
        float du = 0, dv = 0;
        reg.colorPixelToDepth(cu, cv, pc.z(), &du, &dv);
        EXPECT_NEAR(du, static_cast<float>(u), 0.02f);
        EXPECT_NEAR(dv, static_cast<float>(v), 0.02f);
      }
    }
  }
}

// A red brick top seen nadir at 0.5 m: the colour box of its top face (no enlargement)
// must select depth points of that top face. The 15 mm baseline shifts the image by
// 418 * 0.015 / 0.5 = 12.5 px, which the shortcut ignores.
TEST(Registration, PlacesBoxCorrectlyAtHalfMetreWhereShortcutDoesNot) {
  test::SynthScene scene;
  scene.calib = test::d435Calibration(true);
  scene.cameraHeightM = 0.7f;  // top face at 0.5 m
  scene.pitchRad = 1.5707963f;
  scene.noiseRmsAt1mM = 0;
  scene.holeFraction = 0;
  test::SynthBox red;
  scene.boxes.push_back(red);
  Image<std::uint16_t> depth;
  Image<std::uint8_t> labels;
  scene.renderDepth(depth, &labels);
  // The colour box of the top face (0.30 x 0.20 m at 0.5 m), 5 mm inside each edge (the
  // colour distortion bends the face's edges by ~2 px near the corners).
  DepthRegistration reg;
  reg.configure(scene.calib);
  const Point3f top = scene.topCenter(0);
  float cu = 0, cv = 0;
  reg.depthPointToColor(top, &cu, &cv);
  const int halfU = static_cast<int>(0.145f * 454.04f / 0.5f), halfV = static_cast<int>(0.095f * 454.21f / 0.5f);
  const int box[4] = {static_cast<int>(cu) - halfU, static_cast<int>(cv) - halfV, static_cast<int>(cu) + halfU,
                      static_cast<int>(cv) + halfV};

  // Ours: every depth point whose colour projection is inside the box.
  const PixelBox search = reg.colorRoiToDepthBox(box, 0.2f, 8.0f);
  ASSERT_FALSE(search.empty());
  int ours = 0, oursOnTop = 0;
  double sumX = 0, sumU = 0, sumV = 0;
  for (int v = search.y0; v <= search.y1; ++v) {
    for (int u = search.x0; u <= search.x1; ++u) {
      if (depth.at(u, v) == 0) continue;
      const Point3f p = reg.deprojectDepth(u, v, depth.at(u, v));
      float pu = 0, pv = 0;
      reg.depthPointToColor(p, &pu, &pv);
      if (pu < static_cast<float>(box[0]) - 0.5f || pu > static_cast<float>(box[2]) + 0.5f ||
          pv < static_cast<float>(box[1]) - 0.5f || pv > static_cast<float>(box[3]) + 0.5f)
        continue;
      ++ours;
      sumX += static_cast<double>(p.x);
      sumU += u;
      sumV += v;
      oursOnTop += std::fabs(p.z - 0.5f) < 0.002f;
    }
  }
  ASSERT_GT(ours, 1000);
  EXPECT_EQ(oursOnTop, ours) << "all selected points must lie on the top face";
  EXPECT_NEAR(sumX / ours, static_cast<double>(top.x), 0.003);

  // Shortcut: the box corners mapped by intrinsics only, every depth pixel inside taken.
  float su0 = 0, sv0 = 0, su1 = 0, sv1 = 0;
  shortcut(scene.calib, static_cast<float>(box[0]), static_cast<float>(box[1]), &su0, &sv0);
  shortcut(scene.calib, static_cast<float>(box[2]), static_cast<float>(box[3]), &su1, &sv1);
  int cut = 0, cutOnTop = 0;
  for (int v = static_cast<int>(std::ceil(sv0)); v <= static_cast<int>(sv1); ++v) {
    for (int u = static_cast<int>(std::ceil(su0)); u <= static_cast<int>(su1); ++u) {
      if (depth.at(u, v) == 0) continue;
      ++cut;
      cutOnTop += std::fabs(reg.deprojectDepth(u, v, depth.at(u, v)).z - 0.5f) < 0.002f;
    }
  }
  ASSERT_GT(cut, 1000);
  // Where each method puts the box in depth, against the top centre's depth pixel.
  const float trueU = static_cast<float>(scene.calib.depth.fx * static_cast<double>(top.x / top.z) + scene.calib.depth.ppx);
  const float trueV = static_cast<float>(scene.calib.depth.fy * static_cast<double>(top.y / top.z) + scene.calib.depth.ppy);
  const double oursErr = std::hypot(sumU / ours - static_cast<double>(trueU), sumV / ours - static_cast<double>(trueV));
  const double cutErr = std::hypot(0.5 * static_cast<double>(su0 + su1) - static_cast<double>(trueU),
                                   0.5 * static_cast<double>(sv0 + sv1) - static_cast<double>(trueV));
  std::printf("[ registration ] at 0.5 m: ours %.2f px off (%d/%d points on the top), shortcut %.2f px off "
              "(%d/%d on the top)\n", oursErr, oursOnTop, ours, cutErr, cutOnTop, cut);
  EXPECT_LT(oursErr, 2.0) << "box corners are whole pixels; the distortion bends the edges";
  EXPECT_GT(cutErr, 10.0) << "15 mm baseline at 0.5 m = 12.5 px";
  EXPECT_LT(cutOnTop, cut) << "the shortcut pulls in ground beside the top";
}

// mapRow (and deprojectRow) are a cheaper route to exactly the per-pixel results: every calibration shape it
// special-cases (rotated extrinsics, identity extrinsics, colour distortion) must give the
// same bits as deprojectDepth + depthPointToColor, on every stride.
TEST(Registration, MapRowIsBitIdenticalToPerPixelCalls) {
  std::vector<CameraCalibration> calibs = {test::d435Calibration(false), test::d435Calibration(true)};
  CameraCalibration identity = test::d435Calibration(false);
  identity.depthToColor = Extrinsics{};
  calibs.push_back(identity);
  CameraCalibration rotated = test::d435Calibration(true);
  const double r[9] = {0.999995075006061, -0.001206087048604549, -0.002897467455144469, 0.0011999946660047683,
                       0.9999970676945017, -0.0021034769311152517, 0.0028999959351683757, 0.0020999896260130192,
                       0.9999935900130293};
  for (int i = 0; i < 9; ++i) rotated.depthToColor.rotation[i] = r[i];
  calibs.push_back(rotated);
  std::vector<std::uint16_t> row(848);
  for (std::size_t u = 0; u < row.size(); ++u) row[u] = static_cast<std::uint16_t>(u % 7 == 0 ? 0 : 150 + 37 * u);
  for (const CameraCalibration& calib : calibs) {
    DepthRegistration reg;
    reg.configure(calib);
    for (int v : {0, 17, 240, 479}) {
      for (int stride : {1, 3}) {
        const int u0 = 5, count = (848 - u0 + stride - 1) / stride;
        const auto n = static_cast<std::size_t>(count);
        std::vector<float> x(n), y(n), z(n), cu(n), cv(n);
        reg.mapRow(row.data(), v, u0, stride, count, {x.data(), y.data(), z.data(), cu.data(), cv.data()});
        // With the column terms gathered beforehand: the same bits.
        std::vector<float> cols(n), x2(n), y2(n), z2(n), cu2(n), cv2(n);
        reg.columnTerms(u0, stride, count, cols.data());
        reg.mapRow(row.data(), v, u0, stride, count, {x2.data(), y2.data(), z2.data(), cu2.data(), cv2.data()},
                   cols.data());
        std::vector<Point3f> only(static_cast<std::size_t>(count));
        reg.deprojectRow(row.data(), v, u0, stride, count, only.data());
        for (int k = 0; k < count; ++k) {
          const int u = u0 + k * stride;
          if (row[static_cast<std::size_t>(u)] == 0) continue;
          const Point3f p = reg.deprojectDepth(u, v, row[static_cast<std::size_t>(u)]);
          float eu = 0, ev = 0;
          reg.depthPointToColor(p, &eu, &ev);
          const auto i = static_cast<std::size_t>(k);
          ASSERT_EQ(bits(x[i]), bits(p.x)) << u << "," << v;
          ASSERT_EQ(bits(y[i]), bits(p.y)) << u << "," << v;
          ASSERT_EQ(bits(z[i]), bits(p.z)) << u << "," << v;
          ASSERT_EQ(bits(only[i].x), bits(p.x)) << u << "," << v;
          ASSERT_EQ(bits(only[i].y), bits(p.y)) << u << "," << v;
          ASSERT_EQ(bits(only[i].z), bits(p.z)) << u << "," << v;
          ASSERT_EQ(bits(cu[i]), bits(eu)) << u << "," << v;
          ASSERT_EQ(bits(cv[i]), bits(ev)) << u << "," << v;
          ASSERT_EQ(bits(x2[i]), bits(p.x)) << u << "," << v;
          ASSERT_EQ(bits(y2[i]), bits(p.y)) << u << "," << v;
          ASSERT_EQ(bits(z2[i]), bits(p.z)) << u << "," << v;
          ASSERT_EQ(bits(cu2[i]), bits(eu)) << u << "," << v;
          ASSERT_EQ(bits(cv2[i]), bits(ev)) << u << "," << v;
        }
      }
    }
  }
}

// deprojectRowInRange: deprojectDepth's points of the pixels with 0 < z <= maxZ, in pixel order
// and bit for bit, cut at the capacity; with a distorted depth model too (its general path).
TEST(Registration, DeprojectRowInRangeKeepsThePointsInRangeInOrder) {
  CameraCalibration distorted = test::d435Calibration(false);
  distorted.depth.model = DistortionModel::BrownConrady;
  distorted.depth.coeffs[0] = 0.01;
  std::vector<std::uint16_t> row(848);
  for (std::size_t u = 0; u < row.size(); ++u) row[u] = static_cast<std::uint16_t>(u % 7 == 0 ? 0 : 150 + 37 * u);
  const float maxZ = 15.0f;
  for (const CameraCalibration& calib : {test::d435Calibration(false), distorted}) {
    DepthRegistration reg;
    reg.configure(calib);
    for (int v : {0, 240, 479}) {
      for (int stride : {1, 8}) {
        const int u0 = 4, count = (848 - u0 + stride - 1) / stride;
        std::vector<Point3f> want;
        for (int k = 0; k < count; ++k) {
          const int u = u0 + k * stride;
          if (row[static_cast<std::size_t>(u)] == 0) continue;
          const Point3f p = reg.deprojectDepth(u, v, row[static_cast<std::size_t>(u)]);
          if (p.z > 0 && p.z <= maxZ) want.push_back(p);
        }
        ASSERT_GT(want.size(), 10u);
        ASSERT_LT(want.size(), static_cast<std::size_t>(count)) << "some pixels lie beyond maxZ";
        for (const std::size_t cap : {want.size(), want.size() / 2}) {
          std::vector<Point3f> got(want.size());
          const std::size_t n = reg.deprojectRowInRange(row.data(), v, u0, stride, count, maxZ, got.data(), cap);
          ASSERT_EQ(n, cap);
          for (std::size_t i = 0; i < n; ++i) {
            ASSERT_EQ(bits(got[i].x), bits(want[i].x)) << i;
            ASSERT_EQ(bits(got[i].y), bits(want[i].y)) << i;
            ASSERT_EQ(bits(got[i].z), bits(want[i].z)) << i;
          }
        }
      }
    }
  }
}

// depthPointsToColor (four points a step) must give depthPointToColor's bits for every point,
// also behind the colour camera (NaN) and for a count that is no multiple of four.
TEST(Registration, DepthPointsToColorIsBitIdenticalToPerPointCalls) {
  CameraCalibration rotated = test::d435Calibration(true);
  const double r[9] = {0.999995075006061, -0.001206087048604549, -0.002897467455144469, 0.0011999946660047683,
                       0.9999970676945017, -0.0021034769311152517, 0.0028999959351683757, 0.0020999896260130192,
                       0.9999935900130293};
  for (int i = 0; i < 9; ++i) rotated.depthToColor.rotation[i] = r[i];
  for (const CameraCalibration& calib : {test::d435Calibration(false), test::d435Calibration(true), rotated}) {
    DepthRegistration reg;
    reg.configure(calib);
    std::vector<Point3f> pts;
    for (int i = 0; i < 23; ++i) {
      const float t = static_cast<float>(i);
      pts.push_back(Point3f{-1.5f + 0.13f * t, 0.9f - 0.07f * t, i % 5 == 4 ? -0.2f : 0.3f + 0.31f * t});
    }
    std::vector<float> cu(pts.size()), cv(pts.size());
    reg.depthPointsToColor(pts.data(), static_cast<int>(pts.size()), cu.data(), cv.data());
    for (std::size_t k = 0; k < pts.size(); ++k) {
      float eu = 0, ev = 0;
      reg.depthPointToColor(pts[k], &eu, &ev);
      ASSERT_EQ(bits(cu[k]), bits(eu)) << k;
      ASSERT_EQ(bits(cv[k]), bits(ev)) << k;
    }
  }
}

}  // namespace
}  // namespace cuboid
