// SPDX-License-Identifier: MIT
// Convex hull and minimum-area rectangle of a cluster outline.
#include "geometry/brick_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace cuboid {
namespace {

constexpr float kPi = 3.14159265358979f;

// Four floats in one register (GCC/Clang vector extension: SSE on x86-64, NEON on aarch64).
// Element-wise - * and > are the IEEE single-precision operations of the scalar code (no
// fusing under -ffp-contract=off), so a lane's result is the scalar one bit for bit.
using Float4 = float __attribute__((vector_size(16)));
using Int4 = std::int32_t __attribute__((vector_size(16)));

// Twice the signed area of (o, a, b): > 0 for a left turn.
float cross(const Point2f& o, const Point2f& a, const Point2f& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Akl & Toussaint (1978): the points extreme in eight directions (45 degrees apart) span a
// convex polygon inside the hull, so a point inside it is no hull vertex and need not be
// sorted. Moves the other points to the front of `pts` (a permutation: every point stays in
// the span) and returns their number. Only points inside every edge by a margin of 1e-4 of
// the cluster's extent are dropped: far beyond the rounding of the float turn test, so the
// hull found from the rest is the one all points give.
std::size_t dropInterior(Span<Point2f> pts) {
  const std::size_t n = pts.size();
  // Extremes of x, x + y, y, x - y (lowest and highest), first occurrence: the four keys of
  // a point in one vector, each lane kept with its index where strictly lower (higher).
  // (Indices as 32 bits: a hull is taken of at most an ROI's points, a few thousand.)
  const auto keys = [](const Point2f& p) { return Float4{p.x, p.x + p.y, p.y, p.x - p.y}; };
  const auto select = [](Int4 mask, Int4 a, Int4 b) { return (a & mask) | (b & ~mask); };
  const auto bits = [](Float4 v) {
    Int4 i;
    std::memcpy(&i, &v, sizeof i);
    return i;
  };
  Float4 loK = keys(pts[0]), hiK = loK;
  Int4 loI = {0, 0, 0, 0}, hiI = {0, 0, 0, 0};
  for (std::size_t i = 1; i < n; ++i) {
    const Float4 k = keys(pts[i]);
    const auto i32 = static_cast<std::int32_t>(i);
    const Int4 idx = {i32, i32, i32, i32};
    const Int4 lower = k < loK, higher = k > hiK;
    const Int4 loBits = select(lower, bits(k), bits(loK)), hiBits = select(higher, bits(k), bits(hiK));
    std::memcpy(&loK, &loBits, sizeof loK);
    std::memcpy(&hiK, &hiBits, sizeof hiK);
    loI = select(lower, idx, loI);
    hiI = select(higher, idx, hiI);
  }
  std::size_t lo[4], hi[4];
  float loV[4], hiV[4];
  for (int d = 0; d < 4; ++d) {
    lo[d] = static_cast<std::size_t>(loI[d]);
    hi[d] = static_cast<std::size_t>(hiI[d]);
    loV[d] = loK[d];
    hiV[d] = hiK[d];
  }
  // Counter-clockwise (x right, y up): left, lower left, bottom, lower right, right, upper
  // right, top, upper left; repeated points (extreme in two directions) once.
  const std::size_t order[8] = {lo[0], lo[1], lo[2], hi[3], hi[0], hi[1], hi[2], lo[3]};
  Point2f poly[8];
  int m = 0;
  for (std::size_t idx : order) {
    const Point2f& p = pts[idx];
    if (m > 0 && poly[m - 1].x == p.x && poly[m - 1].y == p.y) continue;
    poly[m++] = p;
  }
  if (m > 1 && poly[m - 1].x == poly[0].x && poly[m - 1].y == poly[0].y) --m;
  if (m < 3) return n;
  const float extent = std::max(hiV[0] - loV[0], hiV[2] - loV[2]);
  const float margin = 1e-4f * extent;
  float ex[8], ey[8], need[8];
  for (int k = 0; k < m; ++k) {
    const Point2f& a = poly[k];
    const Point2f& b = poly[(k + 1) % m];
    ex[k] = b.x - a.x;
    ey[k] = b.y - a.y;
    need[k] = margin * std::sqrt(ex[k] * ex[k] + ey[k] * ey[k]);  // cross = |ab| x distance
  }
  // The test of a point against every edge, ex[k] * (q.y - poly[k].y) - ey[k] * (q.x -
  // poly[k].x) > need[k], four edges a step (the same operations lane by lane); lanes past
  // the m edges are forced true.
  Float4 vx[2], vy[2], vex[2], vey[2], vneed[2];
  Int4 pad[2];
  for (int k = 0; k < 8; ++k) {
    const bool edge = k < m;
    vx[k / 4][k % 4] = edge ? poly[k].x : 0.0f;
    vy[k / 4][k % 4] = edge ? poly[k].y : 0.0f;
    vex[k / 4][k % 4] = edge ? ex[k] : 0.0f;
    vey[k / 4][k % 4] = edge ? ey[k] : 0.0f;
    vneed[k / 4][k % 4] = edge ? need[k] : 0.0f;
    pad[k / 4][k % 4] = edge ? 0 : -1;
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Point2f q = pts[i];
    const Float4 qx = {q.x, q.x, q.x, q.x}, qy = {q.y, q.y, q.y, q.y};
    const Int4 in0 = (vex[0] * (qy - vy[0]) - vey[0] * (qx - vx[0]) > vneed[0]) | pad[0];
    const Int4 in1 = (vex[1] * (qy - vy[1]) - vey[1] * (qx - vx[1]) > vneed[1]) | pad[1];
    // Inside every edge: all eight lanes all ones.
    const Int4 all = in0 & in1;
    std::uint64_t half[2];
    std::memcpy(half, &all, sizeof half);
    const bool inside = (half[0] & half[1]) == ~std::uint64_t{0};
    if (!inside) std::swap(pts[kept++], pts[i]);
  }
  return kept;
}

}  // namespace

float wrapAxisAngle(float a) {
  // An axis has no direction, so angles repeat every pi; NaN maps to 0 rather than
  // looping forever.
  if (!std::isfinite(a)) return 0;
  while (a > kPi / 2) a -= kPi;
  while (a <= -kPi / 2) a += kPi;
  return a;
}

std::size_t convexHull(Span<Point2f> pts, Span<Point2f> hull) {
  if (pts.size() == 0 || hull.size() < pts.size() + 1) return 0;
  // Step 1: a large set first drops the points that cannot be hull vertices.
  constexpr std::size_t kFilterFrom = 32;
  const std::size_t n = pts.size() >= kFilterFrom ? dropInterior(pts) : pts.size();
  // Step 2: total order (x, then y) of the rest: std::sort gives the same sequence on every
  // platform.
  std::sort(pts.begin(), pts.begin() + static_cast<std::ptrdiff_t>(n), [](const Point2f& a, const Point2f& b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
  });
  // One or two points are their own hull (callers treat fewer than 3 as degenerate).
  if (n < 3) {
    for (std::size_t i = 0; i < n; ++i) hull[i] = pts[i];
    return n;
  }
  std::size_t k = 0;
  // Lower hull, then upper hull; "<= 0" drops collinear points.
  for (std::size_t i = 0; i < n; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  const std::size_t lower = k + 1;
  for (std::size_t i = n - 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  return k - 1;  // the last point repeats the first
}

float polygonArea(Span<const Point2f> poly) {
  const std::size_t n = poly.size();
  if (n < 3) return 0;
  // Shoelace sum in double: the terms are products of metre coordinates that nearly
  // cancel, and float would lose the area of a small top far from the origin.
  double twice = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Point2f& a = poly[i];
    const Point2f& b = poly[(i + 1) % n];
    twice += static_cast<double>(a.x) * static_cast<double>(b.y) - static_cast<double>(b.x) * static_cast<double>(a.y);
  }
  return static_cast<float>(twice / 2);
}

bool minAreaRect(Span<const Point2f> hull, OrientedRect* rect) {
  const std::size_t n = hull.size();
  if (n < 3) return false;
  // Step 1: every hull edge as a candidate side. Rotating calipers would make this
  // O(h), but h is a few dozen here and the plain double loop is easier to trust.
  float bestArea = -1;
  for (std::size_t i = 0; i < n; ++i) {
    const Point2f& a = hull[i];
    const Point2f& b = hull[(i + 1) % n];
    float ux = b.x - a.x, uy = b.y - a.y;
    const float len = std::sqrt(ux * ux + uy * uy);
    if (!(len > 0)) continue;  // duplicate vertex: no direction
    ux /= len;
    uy /= len;
    // Extents of the hull along the edge (u) and its normal (v).
    float minU = 0, maxU = 0, minV = 0, maxV = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const float dx = hull[j].x - a.x, dy = hull[j].y - a.y;
      const float pu = dx * ux + dy * uy, pv = -dx * uy + dy * ux;
      minU = std::min(minU, pu);
      maxU = std::max(maxU, pu);
      minV = std::min(minV, pv);
      maxV = std::max(maxV, pv);
    }
    // Step 2: keep the smallest box; ties keep the first edge, so the result does not
    // depend on anything but the (sorted, deterministic) hull order.
    const float area = (maxU - minU) * (maxV - minV);
    if (bestArea < 0 || area < bestArea) {
      bestArea = area;
      const float mu = (minU + maxU) / 2, mv = (minV + maxV) / 2;
      rect->cx = a.x + mu * ux - mv * uy;
      rect->cy = a.y + mu * uy + mv * ux;
      // Step 3: name the longer side the length and give its direction as the angle.
      const float su = maxU - minU, sv = maxV - minV;
      if (su >= sv) {
        rect->lengthM = su;
        rect->widthM = sv;
        rect->angleRad = wrapAxisAngle(std::atan2(uy, ux));
      } else {
        rect->lengthM = sv;
        rect->widthM = su;
        rect->angleRad = wrapAxisAngle(std::atan2(ux, -uy));
      }
    }
  }
  return bestArea > 0;
}

}  // namespace cuboid
