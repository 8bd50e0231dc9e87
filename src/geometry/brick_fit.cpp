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
  const std::size_t n = pts.size();
  if (n == 0 || hull.size() < n + 1) return 0;
  // Total order (x, then y): std::sort gives the same sequence on every platform.
  std::sort(pts.begin(), pts.end(), [](const Point2f& a, const Point2f& b) {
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
