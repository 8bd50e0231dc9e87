// SPDX-License-Identifier: MIT
// Convex hull and minimum-area rectangle on sampled rotated rectangles.
#include "geometry/brick_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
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

// The hull without the interior-point filter: every point sorted, the same monotone chain.
std::vector<Point2f> referenceHull(std::vector<Point2f> pts) {
  std::sort(pts.begin(), pts.end(), [](const Point2f& a, const Point2f& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  auto cross = [](const Point2f& o, const Point2f& a, const Point2f& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<Point2f> h(pts.size() + 1);
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  const std::size_t lower = k + 1;
  for (std::size_t i = pts.size() - 1; i-- > 0;) {
    while (k >= lower && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

TEST(BrickFit, HullSkipsOnlyPointsThatCannotBeVertices) {
  // convexHull sorts only the points outside the polygon of the eight extreme points. On
  // noisy brick outlines (a few hundred to a few thousand points, blobs, slivers, exact
  // grids with collinear edges) the hull must be exactly the all-points one, vertex for
  // vertex, and the span must still hold every input point.
  SplitMix64 g(11);
  auto uni = [&g]() { return static_cast<float>(g.next() >> 40) / 16777216.0f; };
  int filtered = 0;
  for (int k = 0; k < 60; ++k) {
    const int n = 32 + 97 * k;
    const float angle = -1.5f + 0.05f * static_cast<float>(k), L = 0.2f + 0.03f * static_cast<float>(k % 20);
    const float W = k % 7 == 0 ? 0.005f : 0.2f, cx = 2.0f - 0.1f * static_cast<float>(k), cy = 0.7f;
    std::vector<Point2f> pts;
    for (int i = 0; i < n; ++i) {
      float s = (uni() - 0.5f) * L, t = (uni() - 0.5f) * W;
      if (k % 5 == 1) {  // a grid: many collinear points on the edges
        s = L * (static_cast<float>(i % 20) / 19.0f - 0.5f);
        t = W * (static_cast<float>(i / 20 % 10) / 9.0f - 0.5f);
      } else if (k % 5 == 2) {  // a noisy ellipse-like blob
        const float a = 6.2831853f * uni(), r = std::sqrt(uni());
        s = 0.5f * L * r * std::cos(a) + 0.01f * (uni() - 0.5f);
        t = 0.5f * W * r * std::sin(a);
      }
      pts.push_back(Point2f{cx + s * std::cos(angle) - t * std::sin(angle), cy + s * std::sin(angle) + t * std::cos(angle)});
    }
    const std::vector<Point2f> want = referenceHull(pts);
    std::vector<Point2f> work = pts, hull(pts.size() + 1);
    const std::size_t hn = convexHull(Span<Point2f>(work.data(), work.size()), Span<Point2f>(hull.data(), hull.size()));
    ASSERT_EQ(hn, want.size()) << k;
    for (std::size_t i = 0; i < hn; ++i) {
      EXPECT_EQ(hull[i].x, want[i].x) << k << " vertex " << i;
      EXPECT_EQ(hull[i].y, want[i].y) << k << " vertex " << i;
    }
    auto byXy = [](const Point2f& a, const Point2f& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); };
    std::vector<Point2f> a = pts, b = work;
    std::sort(a.begin(), a.end(), byXy);
    std::sort(b.begin(), b.end(), byXy);
    for (std::size_t i = 0; i < a.size(); ++i) ASSERT_TRUE(a[i].x == b[i].x && a[i].y == b[i].y) << k << " lost a point";
    // Whether the filter ran: the span is no longer fully sorted.
    filtered += std::is_sorted(work.begin(), work.end(), byXy) ? 0 : 1;
  }
  EXPECT_GT(filtered, 40) << "the interior filter should skip points in most of these sets";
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
