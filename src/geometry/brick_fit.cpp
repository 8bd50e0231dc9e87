// SPDX-License-Identifier: MIT
// Convex hull and minimum-area rectangle of a cluster outline.
#include "geometry/brick_fit.h"

#include <algorithm>
#include <cmath>

namespace cuboid {
namespace {

constexpr float kPi = 3.14159265358979f;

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
  // Extremes of x, x + y, y, x - y (lowest and highest), first occurrence.
  std::size_t lo[4] = {0, 0, 0, 0}, hi[4] = {0, 0, 0, 0};
  float loV[4], hiV[4];
  auto keys = [](const Point2f& p, float k[4]) {
    k[0] = p.x;
    k[1] = p.x + p.y;
    k[2] = p.y;
    k[3] = p.x - p.y;
  };
  keys(pts[0], loV);
  keys(pts[0], hiV);
  for (std::size_t i = 1; i < n; ++i) {
    float k[4];
    keys(pts[i], k);
    for (int d = 0; d < 4; ++d) {
      if (k[d] < loV[d]) {
        loV[d] = k[d];
        lo[d] = i;
      }
      if (k[d] > hiV[d]) {
        hiV[d] = k[d];
        hi[d] = i;
      }
    }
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
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Point2f q = pts[i];
    bool inside = true;
    for (int k = 0; k < m; ++k) inside = inside && ex[k] * (q.y - poly[k].y) - ey[k] * (q.x - poly[k].x) > need[k];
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
