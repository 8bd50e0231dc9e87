// SPDX-License-Identifier: MIT
// Convex hull and minimum-area rectangle on sampled rotated rectangles.
#include "geometry/brick_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "geometry/ransac_plane.h"

namespace cuboid {
namespace {

TEST(BrickFit, MinAreaRectRecoversRotatedRectangle) {
  SplitMix64 g(3);
  auto uni = [&g]() { return static_cast<float>(g.next() >> 40) / 16777216.0f; };
  for (int k = 0; k < 12; ++k) {
    const float angle = -1.5f + 0.27f * static_cast<float>(k);
    const float L = 0.6f, W = 0.2f, cx = 0.3f, cy = -1.1f;
    std::vector<Point2f> pts;
    for (int i = 0; i < 400; ++i) {
      const float s = (uni() - 0.5f) * L, t = (uni() - 0.5f) * W;
      pts.push_back(Point2f{cx + s * std::cos(angle) - t * std::sin(angle), cy + s * std::sin(angle) + t * std::cos(angle)});
    }
    // The four corners, so the hull is exactly the rectangle.
    for (int c = 0; c < 4; ++c) {
      const float s = (c & 1 ? 0.5f : -0.5f) * L, t = (c & 2 ? 0.5f : -0.5f) * W;
      pts.push_back(Point2f{cx + s * std::cos(angle) - t * std::sin(angle), cy + s * std::sin(angle) + t * std::cos(angle)});
    }
    std::vector<Point2f> hull(pts.size() + 1);
    const std::size_t hn = convexHull(Span<Point2f>(pts.data(), pts.size()), Span<Point2f>(hull.data(), hull.size()));
    ASSERT_EQ(hn, 4u);
    EXPECT_NEAR(polygonArea(Span<const Point2f>(hull.data(), hn)), L * W, 1e-4f);
    OrientedRect r;
    ASSERT_TRUE(minAreaRect(Span<const Point2f>(hull.data(), hn), &r));
    EXPECT_NEAR(r.lengthM, L, 1e-4f);
    EXPECT_NEAR(r.widthM, W, 1e-4f);
    EXPECT_NEAR(r.cx, cx, 1e-4f);
    EXPECT_NEAR(r.cy, cy, 1e-4f);
    EXPECT_NEAR(std::fabs(wrapAxisAngle(r.angleRad - angle)), 0.0f, 1e-3f) << k;
  }
}

TEST(BrickFit, DegenerateOutlines) {
  std::vector<Point2f> hull(8);
  EXPECT_EQ(convexHull(Span<Point2f>(), Span<Point2f>(hull.data(), hull.size())), 0u);
  Point2f line[4] = {{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  const std::size_t hn = convexHull(Span<Point2f>(line, 4), Span<Point2f>(hull.data(), hull.size()));
  EXPECT_LT(hn, 3u);
  OrientedRect r;
  EXPECT_FALSE(minAreaRect(Span<const Point2f>(hull.data(), hn), &r));
  Point2f same[3] = {{1, 1}, {1, 1}, {1, 1}};
  EXPECT_LT(convexHull(Span<Point2f>(same, 3), Span<Point2f>(hull.data(), hull.size())), 3u);
  // Too small an output buffer: refused, not overrun.
  Point2f four[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_EQ(convexHull(Span<Point2f>(four, 4), Span<Point2f>(hull.data(), 4)), 0u);
}

TEST(BrickFit, WrapAxisAngle) {
  EXPECT_NEAR(wrapAxisAngle(3.14159265f), 0.0f, 1e-5f);
  EXPECT_NEAR(wrapAxisAngle(-1.5707964f), 1.5707964f, 1e-5f);
  EXPECT_NEAR(wrapAxisAngle(2.0f), 2.0f - 3.14159265f, 1e-5f);
  EXPECT_EQ(wrapAxisAngle(std::nanf("")), 0.0f);
}

}  // namespace
}  // namespace cuboid
