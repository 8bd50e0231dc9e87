// SPDX-License-Identifier: MIT
// Tests of synth's ray/box/plane intersection, footprint overlap, sinCos and PRNG.
#include <cmath>

#include <gtest/gtest.h>

#include "synth/prng.h"
#include "synth/raycast.h"

namespace cuboid::synth {
namespace {

OrientedBox box(double x, double y, double yawRad, double l, double w, double h) {
  OrientedBox b;
  sinCos(yawRad, &b.sinYaw, &b.cosYaw);
  b.half = Eigen::Vector3d(l / 2, w / 2, h / 2);
  b.center = Eigen::Vector3d(x, y, h / 2);
  return b;
}

TEST(SinCos, MatchesLibmOverManyTurns) {
  double worst = 0;
  for (int i = -20000; i <= 20000; ++i) {
    const double a = i * 0.001357;
    double s, c;
    sinCos(a, &s, &c);
    worst = std::max(worst, std::max(std::fabs(s - std::sin(a)), std::fabs(c - std::cos(a))));
  }
  EXPECT_LT(worst, 1e-14);
}

TEST(RayBox, DownwardRayHitsTopFace) {
  const OrientedBox b = box(0, 0, 0.3, 0.6, 0.2, 0.2);
  const BoxHit hit = intersectBox(b, Ray{{0.01, 0.02, 3.0}, {0, 0, -1}}, 1e-9);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.t, 2.8, 1e-12);
  EXPECT_EQ(hit.face, BoxFace::Top);
}

TEST(RayBox, SideRayEntersTheFacingSide) {
  // Yaw 90 deg: the box's length axis u is world +y, so a ray along -y enters +u.
  const OrientedBox b = box(0, 0, 3.14159265358979323846 / 2, 0.6, 0.2, 0.2);
  const BoxHit hit = intersectBox(b, Ray{{0, 5, 0.1}, {0, -1, 0}}, 1e-9);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.t, 5 - 0.3, 1e-9);
  EXPECT_EQ(hit.face, BoxFace::PosU);
  const Eigen::Vector3d n = faceNormal(b, hit.face);
  EXPECT_NEAR(n.y(), 1.0, 1e-12);
}

TEST(RayBox, MissesBesideAndBehind) {
  const OrientedBox b = box(0, 0, 0, 0.3, 0.2, 0.2);
  EXPECT_FALSE(intersectBox(b, Ray{{0.2, 0, 3}, {0, 0, -1}}, 1e-9).hit);   // beside (half length 0.15)
  EXPECT_FALSE(intersectBox(b, Ray{{0, 0, 3}, {0, 0, 1}}, 1e-9).hit);      // pointing away
  EXPECT_FALSE(intersectBox(b, Ray{{0, 0, 0.1}, {0, 0, -1}}, 1e-9).hit);   // starts inside
  EXPECT_FALSE(intersectBox(b, Ray{{0, 0, 3}, {0, 0, -1}}, 2.9).hit);      // entry before tMin
}

TEST(RayGround, HitsBelowOnly) {
  EXPECT_NEAR(intersectGround(Ray{{1, 2, 2}, {0.5, 0, -1}}), 2.0, 1e-15);
  EXPECT_LT(intersectGround(Ray{{1, 2, 2}, {0, 0, 1}}), 0);
  EXPECT_LT(intersectGround(Ray{{1, 2, 2}, {1, 0, 0}}), 0);
}

TEST(Footprint, TouchingRotatedAndSeparate) {
  const OrientedBox a = box(0, 0, 0, 0.6, 0.2, 0.2);
  EXPECT_TRUE(footprintsOverlap(a, box(0.2, 0.1, 0.7, 0.3, 0.2, 0.2), 0));
  EXPECT_FALSE(footprintsOverlap(a, box(0, 0.203, 0, 0.6, 0.2, 0.2), 0));        // 3 mm gap
  EXPECT_TRUE(footprintsOverlap(a, box(0, 0.203, 0, 0.6, 0.2, 0.2), 0.002));     // margin closes it
  EXPECT_FALSE(footprintsOverlap(a, box(0.5, 0.3, 0.785, 0.3, 0.2, 0.2), 0));    // diagonal, apart
}

TEST(Rng, SameSeedSameStreamAndSaneMoments) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t x = a.next();
    EXPECT_EQ(x, b.next());
    differs = differs || x != c.next();
  }
  EXPECT_TRUE(differs);
  double sum = 0, sum2 = 0;
  int lo = 0, hi = 0;
  for (int i = 0; i < 200000; ++i) {
    const double n = a.normal();
    sum += n;
    sum2 += n * n;
    const int k = a.uniformInt(-2, 2);
    ASSERT_GE(k, -2);
    ASSERT_LE(k, 2);
    lo += k == -2;
    hi += k == 2;
  }
  EXPECT_NEAR(sum / 200000, 0.0, 0.01);
  EXPECT_NEAR(sum2 / 200000, 1.0, 0.02);
  EXPECT_NEAR(lo / 200000.0, 0.2, 0.01);
  EXPECT_NEAR(hi / 200000.0, 0.2, 0.01);
}

}  // namespace
}  // namespace cuboid::synth
