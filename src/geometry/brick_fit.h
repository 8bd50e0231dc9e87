// SPDX-License-Identifier: MIT
// Outline of a cluster in the ground plane: convex hull and minimum-area oriented rectangle.
#pragma once

#include <cstddef>

#include "cuboid/span.h"

namespace cuboid {

/// A point in the ground plane's own 2-D coordinates, metres.
struct Point2f {
  float x = 0, y = 0;
};

/// An oriented rectangle: centre, half sizes along its own axes, and the angle of the
/// long axis (lengthM >= widthM) from the x axis, radians in (-pi/2, pi/2].
struct OrientedRect {
  float cx = 0, cy = 0;
  float lengthM = 0, widthM = 0;
  float angleRad = 0;
  float area() const { return lengthM * widthM; }
};

/// Convex hull (Andrew's monotone chain, 1979) of `points`, which it reorders (every point
/// stays in the span; the ones inside the polygon of the extreme points are not sorted).
/// Writes the hull counter-clockwise into `hull` (needs points.size() + 1 entries) and
/// returns its size; collinear points are dropped. 0 for empty input.
std::size_t convexHull(Span<Point2f> points, Span<Point2f> hull);

/// Area of a simple polygon (shoelace), m^2, positive for counter-clockwise order.
float polygonArea(Span<const Point2f> polygon);

/// Minimum-area rectangle enclosing a convex polygon: one side lies on a hull edge
/// (Freeman & Shapira 1975), so trying every edge direction is exact. O(h^2) for h
/// vertices, which is cheap for the few dozen vertices of a brick top. Returns false for
/// fewer than 3 vertices (a degenerate outline).
bool minAreaRect(Span<const Point2f> hull, OrientedRect* rect);

/// Wraps an angle into (-pi/2, pi/2] (an axis has no sign).
float wrapAxisAngle(float angleRad);

}  // namespace cuboid
