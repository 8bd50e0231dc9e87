// SPDX-License-Identifier: MIT
// SilhouetteFit: a brick's box posed on masks drawn from known poses.
#include "geometry/silhouette_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "synthetic_depth.h"

namespace cuboid {
namespace {

constexpr std::uint8_t kLabel = 3;

// The ground seen by a camera `heightM` above it, pitched down by `pitchRad` (depth frame:
// x right, y down, z forward): n = (0, -cos, -sin) towards the camera, d = height, and the
// basis e1 = x, e2 = n x e1. A brick of `dims` on it at level `level`.
BoxOnPlane brickOnGround(float heightM, float pitchRad, float lengthM, float widthM, int level = 1) {
  BoxOnPlane box;
  const float c = std::cos(pitchRad), s = std::sin(pitchRad);
  box.n[0] = 0;
  box.n[1] = -c;
  box.n[2] = -s;
  box.d = heightM;
  box.e1[0] = 1;
  box.e1[1] = 0;
  box.e1[2] = 0;
  box.e2[0] = 0;
  box.e2[1] = -s;
  box.e2[2] = c;
  box.bottomM = 0.2f * static_cast<float>(level - 1);
  box.topM = 0.2f * static_cast<float>(level);
  box.lengthM = lengthM;
  box.widthM = widthM;
  return box;
}

// Where the optical axis meets the ground, in the ground basis (b along e2).
BoxPose poseOnAxis(float heightM, float pitchRad, float yawRad) {
  return BoxPose{0.0f, heightM * std::cos(pitchRad) / std::sin(pitchRad), yawRad};
}

// Independent of SilhouetteFit's row spans: a pixel centre is inside a counter-clockwise
// convex polygon when it is left of (or on) every edge.
bool insideConvex(const Point2f* poly, std::size_t n, float x, float y) {
  for (std::size_t i = 0; i < n; ++i) {
    const Point2f& p = poly[i];
    const Point2f& q = poly[(i + 1) % n];
    if ((q.x - p.x) * (y - p.y) - (q.y - p.y) * (x - p.x) < 0) return false;
  }
  return true;
}

// Marks the silhouette of `box` at `pose` with `label` in `mask`.
void paint(const DepthRegistration& reg, const BoxOnPlane& box, const BoxPose& pose, std::uint8_t label,
           Image<std::uint8_t>& mask) {
  Point2f hull[9];
  const std::size_t n = SilhouetteFit::silhouette(reg, box, pose, hull);
  ASSERT_GE(n, 4u);
  for (int y = 0; y < mask.height(); ++y)
    for (int x = 0; x < mask.width(); ++x)
      if (insideConvex(hull, n, static_cast<float>(x), static_cast<float>(y))) mask.at(x, y) = label;
}

struct FitRig {
  CameraCalibration calib = test::d435Calibration(true);
  DepthRegistration reg;
  SilhouetteFit fit;
  Image<std::uint8_t> mask;
  FitRig() {
    reg.configure(calib);
    fit.configure(calib.color.width, calib.color.height);
    mask.allocate(calib.color.width, calib.color.height);
  }
};

float shiftOf(const BoxPose& a, const BoxPose& b) { return std::hypot(a.a - b.a, a.b - b.b); }

TEST(SilhouetteFit, SilhouetteIsTheConvexHullOfTheProjectedCorners) {
  FitRig s;
  const BoxOnPlane box = brickOnGround(2.5f, 0.6f, 0.6f, 0.2f);
  const BoxPose pose = poseOnAxis(2.5f, 0.6f, 0.4f);
  Point2f hull[9];
  const std::size_t n = SilhouetteFit::silhouette(s.reg, box, pose, hull);
  // A box seen from above at an angle: the top and two or three sides, six or four corners
  // on the outline.
  ASSERT_GE(n, 4u);
  ASSERT_LE(n, 8u);
  float area = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Point2f& p = hull[i];
    const Point2f& q = hull[(i + 1) % n];
    area += p.x * q.y - q.x * p.y;
  }
  EXPECT_GT(area, 0.0f);  // counter-clockwise
  // The pose's centre at mid-height projects inside it, near the image centre.
  const float h = 0.1f - box.d;
  Point3f c{pose.a * box.e1[0] + pose.b * box.e2[0] + h * box.n[0], pose.a * box.e1[1] + pose.b * box.e2[1] + h * box.n[1],
            pose.a * box.e1[2] + pose.b * box.e2[2] + h * box.n[2]};
  float u = 0, v = 0;
  s.reg.depthPointToColor(c, &u, &v);
  EXPECT_TRUE(insideConvex(hull, n, u, v));
  EXPECT_NEAR(u, s.calib.color.ppx, 40.0f);
}

// From starts up to 7 cm and 0.1 rad off, the fit returns to the pose the mask was drawn
// from, for each class's footprint, near and far, and under several yaws.
TEST(SilhouetteFit, ReturnsToThePoseTheMaskWasDrawnFrom) {
  FitRig s;
  const float dims[4][2] = {{0.3f, 0.2f}, {0.6f, 0.2f}, {1.2f, 0.2f}, {1.8f, 0.2f}};
  const float views[3][2] = {{2.0f, 0.9f}, {3.0f, 0.6f}, {3.5f, 0.7f}};  // camera height, pitch
  const float starts[4][3] = {{0.06f, 0.0f, 0.0f}, {0.0f, -0.06f, 0.05f}, {-0.05f, 0.05f, -0.1f}, {0.04f, 0.04f, 0.1f}};
  int cases = 0;
  for (const auto& d : dims) {
    for (const auto& view : views) {
      for (float yaw : {-1.1f, 0.2f, 0.9f}) {
        const BoxOnPlane box = brickOnGround(view[0], view[1], d[0], d[1]);
        const BoxPose truth = poseOnAxis(view[0], view[1], yaw);
        for (int y = 0; y < s.mask.height(); ++y)
          for (int x = 0; x < s.mask.width(); ++x) s.mask.at(x, y) = 0;
        paint(s.reg, box, truth, kLabel, s.mask);
        for (const auto& st : starts) {
          BoxPose pose{truth.a + st[0], truth.b + st[1], truth.yawRad + st[2]};
          SilhouetteScore score;
          ASSERT_TRUE(s.fit.fit(s.reg, s.mask.view().asConst(), kLabel, box, 0.15f, &pose, &score));
          EXPECT_LT(shiftOf(pose, truth), 0.012f) << "dims " << d[0] << " view " << view[0] << " yaw " << yaw;
          // The yaw to where it moves the box's ends by under 8 mm (the search's finest yaw
          // step moves them by 5 mm).
          EXPECT_LT(std::fabs(pose.yawRad - truth.yawRad) * 0.5f * d[0], 0.008f) << "dims " << d[0] << " yaw " << yaw;
          EXPECT_GT(score.agreement(), 0.97f);
          ++cases;
        }
      }
    }
  }
  EXPECT_EQ(cases, 4 * 3 * 3 * 4);
}

// A start farther off than the reach (0.25 m for a reach of 0.15 m): the fit ends at its
// reach, towards the pose, and a second fit from there (as step 10g does for a fit that
// ended at its reach) reaches the pose.
TEST(SilhouetteFit, AFitHeldAtItsReachGetsThereFromWhereItStopped) {
  FitRig s;
  const BoxOnPlane box = brickOnGround(3.5f, 0.7f, 0.6f, 0.2f);
  int cases = 0;
  for (float yaw : {-0.8f, 0.3f}) {
    const BoxPose truth = poseOnAxis(3.5f, 0.7f, yaw);
    for (int y = 0; y < s.mask.height(); ++y)
      for (int x = 0; x < s.mask.width(); ++x) s.mask.at(x, y) = 0;
    paint(s.reg, box, truth, kLabel, s.mask);
    for (float dir : {0.0f, 1.6f, 3.1f}) {
      const BoxPose start{truth.a + 0.25f * std::cos(dir), truth.b + 0.25f * std::sin(dir), truth.yawRad};
      BoxPose pose = start;
      SilhouetteScore score;
      ASSERT_TRUE(s.fit.fit(s.reg, s.mask.view().asConst(), kLabel, box, 0.15f, &pose, &score));
      EXPECT_GT(shiftOf(pose, start), 0.13f) << "yaw " << yaw << " dir " << dir;
      EXPECT_LT(shiftOf(pose, truth), shiftOf(start, truth) - 0.1f);
      ASSERT_TRUE(s.fit.fit(s.reg, s.mask.view().asConst(), kLabel, box, 0.15f, &pose, &score));
      EXPECT_LT(shiftOf(pose, truth), 0.012f) << "yaw " << yaw << " dir " << dir;
      EXPECT_GT(score.agreement(), 0.97f);
      ++cases;
    }
  }
  EXPECT_EQ(cases, 6);
}

// A brick of the same colour touching the fitted one end to end, and a second brick stacked
// under it, make the mask larger than the box: the pose must not slide into them.
TEST(SilhouetteFit, IgnoresTheClassBeyondTheBox) {
  FitRig s;
  const float pitch = 0.7f, height = 3.0f;
  for (float yaw : {0.3f, -0.8f}) {
    // End to end, 2 mm apart.
    {
      const BoxOnPlane box = brickOnGround(height, pitch, 0.6f, 0.2f);
      const BoxPose truth = poseOnAxis(height, pitch, yaw);
      const BoxPose neighbour{truth.a + 0.602f * std::cos(yaw), truth.b + 0.602f * std::sin(yaw), yaw};
      for (int y = 0; y < s.mask.height(); ++y)
        for (int x = 0; x < s.mask.width(); ++x) s.mask.at(x, y) = 0;
      paint(s.reg, box, truth, kLabel, s.mask);
      paint(s.reg, box, neighbour, kLabel, s.mask);
      BoxPose pose{truth.a + 0.05f * std::cos(yaw), truth.b + 0.05f * std::sin(yaw), yaw};
      SilhouetteScore score;
      ASSERT_TRUE(s.fit.fit(s.reg, s.mask.view().asConst(), kLabel, box, 0.15f, &pose, &score));
      EXPECT_LT(shiftOf(pose, truth), 0.015f) << "touching, yaw " << yaw;
    }
    // Stacked: the fitted box is level 2, on a level-1 brick of its colour.
    {
      const BoxOnPlane upper = brickOnGround(height, pitch, 0.6f, 0.2f, 2);
      const BoxOnPlane lower = brickOnGround(height, pitch, 0.6f, 0.2f, 1);
      const BoxPose truth = poseOnAxis(height, pitch, yaw);
      for (int y = 0; y < s.mask.height(); ++y)
        for (int x = 0; x < s.mask.width(); ++x) s.mask.at(x, y) = 0;
      paint(s.reg, lower, truth, kLabel, s.mask);
      paint(s.reg, upper, truth, kLabel, s.mask);
      BoxPose pose{truth.a, truth.b - 0.05f, yaw};
      SilhouetteScore score;
      ASSERT_TRUE(s.fit.fit(s.reg, s.mask.view().asConst(), kLabel, upper, 0.15f, &pose, &score));
      EXPECT_LT(shiftOf(pose, truth), 0.015f) << "stacked, yaw " << yaw;
    }
  }
}

// A brick of another colour in front hides the lower part of the fitted one (its near
// side and the near half of its top): hidden pixels count neither way, so the fit stays
// where the visible far edges put it. Were they counted as background, the box would move
// away from the occluder.
TEST(SilhouetteFit, ABrickOfAnotherColourInFrontDoesNotPushThePose) {
  FitRig s;
  const float pitch = 0.6f, height = 2.5f;
  const BoxOnPlane box = brickOnGround(height, pitch, 0.3f, 0.2f);
  const BoxOnPlane front = brickOnGround(height, pitch, 0.6f, 0.2f);
  for (float yaw : {0.0f, 0.5f}) {
    const BoxPose truth = poseOnAxis(height, pitch, yaw);
    // The occluder: a green brick 0.2 m nearer the camera along e2, painted after.
    const BoxPose occluder{truth.a, truth.b - 0.2f, 0.0f};
    for (int y = 0; y < s.mask.height(); ++y)
      for (int x = 0; x < s.mask.width(); ++x) s.mask.at(x, y) = 0;
    paint(s.reg, box, truth, kLabel, s.mask);
    paint(s.reg, front, occluder, 2, s.mask);
    for (float start : {-0.04f, 0.0f, 0.04f}) {
      BoxPose pose{truth.a, truth.b + start, yaw};
      SilhouetteScore score;
      ASSERT_TRUE(s.fit.fit(s.reg, s.mask.view().asConst(), kLabel, box, 0.15f, &pose, &score));
      EXPECT_LT(shiftOf(pose, truth), 0.012f) << "yaw " << yaw << " start " << start;
      EXPECT_GT(score.hidden, 0);
      EXPECT_GT(score.agreement(), 0.95f);
    }
  }
}

// topCover() reads the top face only: at the pose a green brick was drawn from, all of its top
// is the class; turned across it onto a blue brick beside it, a third of it is blue.
TEST(SilhouetteFit, TopCoverCountsTheTopFacePixelsByClass) {
  FitRig s;
  const float pitch = 0.6f, height = 2.5f;
  const BoxOnPlane box = brickOnGround(height, pitch, 0.6f, 0.2f);
  const BoxPose truth = poseOnAxis(height, pitch, 0.0f);
  const BoxPose beside{truth.a, truth.b + 0.2f, 0.0f};
  for (int y = 0; y < s.mask.height(); ++y)
    for (int x = 0; x < s.mask.width(); ++x) s.mask.at(x, y) = 0;
  paint(s.reg, box, beside, 2, s.mask);
  paint(s.reg, box, truth, kLabel, s.mask);
  const TopCover at = SilhouetteFit::topCover(s.reg, s.mask.view().asConst(), kLabel, box, truth);
  ASSERT_GT(at.pixels, 500);  // 0.6 x 0.2 m at ~4 m along the ray: several thousand pixels, read on a grid
  EXPECT_EQ(at.other, 0);
  EXPECT_GT(at.matched, at.pixels * 97 / 100);  // the top's own edge pixels may fall outside the painted hull
  const BoxPose turned{truth.a, truth.b + 0.1f, 1.5707963f};
  const TopCover across = SilhouetteFit::topCover(s.reg, s.mask.view().asConst(), kLabel, box, turned);
  ASSERT_GT(across.pixels, 500);
  const float other = static_cast<float>(across.other) / static_cast<float>(across.pixels);
  const float matched = static_cast<float>(across.matched) / static_cast<float>(across.pixels);
  EXPECT_GT(other, 0.25f);
  EXPECT_LT(other, 0.5f);
  EXPECT_GT(matched, 0.25f);
  EXPECT_LT(matched + other, 0.9f);  // the rest lies on the ground
  // Without a mask nothing is counted.
  EXPECT_EQ(SilhouetteFit::topCover(s.reg, ImageView<const std::uint8_t>(), kLabel, box, truth).pixels, 0);
}

// bandUnexplained(): the class in the band around a box, less what other boxes' silhouettes
// (grown by the band) cover. A lone brick leaves its band free; a brick of the class beside
// it fills one side until that brick is given as explaining it; a larger box of the class
// (a 0.25 m cube under a red brick's box) fills the band all round.
TEST(SilhouetteFit, BandUnexplainedIsTheClassAroundTheBoxThatNoOtherBoxCovers) {
  FitRig s;
  const float pitch = 0.6f, height = 2.5f;
  const BoxOnPlane brick = brickOnGround(height, pitch, 0.3f, 0.2f);
  auto clear = [&] {
    for (int y = 0; y < s.mask.height(); ++y)
      for (int x = 0; x < s.mask.width(); ++x) s.mask.at(x, y) = 0;
  };
  auto share = [](const PairBand& b) { return static_cast<float>(b.unexplained) / static_cast<float>(b.band); };
  const BoxPose truth = poseOnAxis(height, pitch, 0.4f);
  // Beside it along its width axis, touching.
  const BoxPose beside{truth.a - 0.2f * std::sin(truth.yawRad), truth.b + 0.2f * std::cos(truth.yawRad), truth.yawRad};
  // The brick's silhouette first, then those that may explain its band.
  const GrownSilhouette sils[2] = {SilhouetteFit::grownSilhouette(s.reg, brick, truth, 3),
                                   SilhouetteFit::grownSilhouette(s.reg, brick, beside, 3)};
  auto band = [&](std::size_t count, int innerPx = 0) {
    return SilhouetteFit::bandUnexplained(s.mask.view().asConst(), kLabel, sils, count, 0, innerPx);
  };
  clear();
  paint(s.reg, brick, truth, kLabel, s.mask);
  const PairBand alone = band(1);
  ASSERT_GT(alone.band, 100);
  EXPECT_LT(share(alone), 0.05f);
  paint(s.reg, brick, beside, kLabel, s.mask);
  const PairBand pair = band(1);
  EXPECT_GT(share(pair), 0.15f);
  const PairBand explained = band(2);
  EXPECT_EQ(explained.band, pair.band);
  EXPECT_LT(share(explained), 0.05f);
  // A 0.25 m cube where the brick's box is posed.
  clear();
  BoxOnPlane cube = brickOnGround(height, pitch, 0.25f, 0.25f);
  cube.topM = 0.25f;
  paint(s.reg, cube, truth, kLabel, s.mask);
  const PairBand larger = band(1);
  EXPECT_GT(share(larger), 0.3f);  // over step 10i's kMaxUnexplainedSpill
  // The far ring (20 px out): free around the cube, full where the ground itself reads as
  // the class.
  const PairBand cubeFar = band(1, 20);
  ASSERT_GT(cubeFar.band, larger.band);
  EXPECT_EQ(cubeFar.unexplained, 0);
  for (int y = 0; y < s.mask.height(); ++y)
    for (int x = 0; x < s.mask.width(); ++x) s.mask.at(x, y) = kLabel;
  const PairBand groundFar = band(1, 20), ground = band(1);
  EXPECT_EQ(groundFar.unexplained, groundFar.band);
  EXPECT_EQ(ground.unexplained, ground.band);
  // More other boxes than it can hold: nothing is judged.
  std::vector<GrownSilhouette> many(SilhouetteFit::kMaxExplaining + 2,
                                    SilhouetteFit::grownSilhouette(s.reg, brick, BoxPose{truth.a + 5.0f, truth.b, 0.0f}, 3));
  many[0] = sils[0];
  EXPECT_EQ(SilhouetteFit::bandUnexplained(s.mask.view().asConst(), kLabel, many.data(), many.size(), 0).unexplained, 0);
}

// No pixel of the class: the fit stays within its reach and says so by its agreement.
TEST(SilhouetteFit, AnEmptyMaskGivesNoAgreementAndStaysInReach) {
  FitRig s;
  const BoxOnPlane box = brickOnGround(2.5f, 0.6f, 1.2f, 0.2f);
  const BoxPose start = poseOnAxis(2.5f, 0.6f, 0.3f);
  BoxPose pose = start;
  SilhouetteScore score;
  ASSERT_TRUE(s.fit.fit(s.reg, s.mask.view().asConst(), kLabel, box, 0.1f, &pose, &score));
  EXPECT_EQ(score.matched, 0);
  EXPECT_GT(score.inside, 0);
  EXPECT_LE(shiftOf(pose, start), 0.1f + 1e-6f);
  EXPECT_LE(std::fabs(pose.yawRad - start.yawRad), 0.35f + 1e-6f);
  // A mask of another size, a zero reach or a box behind the camera: nothing is done.
  Image<std::uint8_t> small(100, 100);
  pose = start;
  EXPECT_FALSE(s.fit.fit(s.reg, small.view().asConst(), kLabel, box, 0.1f, &pose, &score));
  EXPECT_FALSE(s.fit.fit(s.reg, s.mask.view().asConst(), kLabel, box, 0.0f, &pose, &score));
  BoxOnPlane behind = box;
  behind.d = -2.5f;
  EXPECT_FALSE(s.fit.fit(s.reg, s.mask.view().asConst(), kLabel, behind, 0.1f, &pose, &score));
  EXPECT_EQ(pose.a, start.a);
  EXPECT_EQ(pose.b, start.b);
}

// A box partly outside the image: only its pixels inside count, nothing is read outside
// (AddressSanitizer checks the reads).
TEST(SilhouetteFit, ABoxAtTheImageBorderIsFittedWithinTheImage) {
  FitRig s;
  const BoxOnPlane box = brickOnGround(2.0f, 0.8f, 1.8f, 0.2f);
  BoxPose truth = poseOnAxis(2.0f, 0.8f, 0.0f);
  truth.a += 1.4f;  // the right end leaves the image
  paint(s.reg, box, truth, kLabel, s.mask);
  BoxPose pose{truth.a, truth.b + 0.04f, 0.02f};
  SilhouetteScore score;
  ASSERT_TRUE(s.fit.fit(s.reg, s.mask.view().asConst(), kLabel, box, 0.15f, &pose, &score));
  EXPECT_LT(std::fabs(pose.b - truth.b), 0.012f);
  EXPECT_GT(score.agreement(), 0.95f);
}

}  // namespace
}  // namespace cuboid
