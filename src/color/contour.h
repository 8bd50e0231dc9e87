// SPDX-License-Identifier: MIT
// Outer contour tracing, Douglas-Peucker simplification, convex hull and minimum-area rectangle.
#pragma once

#include <climits>
#include <cstdint>

#include "cuboid/image_view.h"
#include "cuboid/span.h"

namespace cuboid {

/// An integer pixel position (column, row).
struct PointI {
  std::int32_t x = 0, y = 0;
};

/// A rotated rectangle in colour pixels. Pixel (x, y) covers [x-0.5, x+0.5] x [y-0.5, y+0.5],
/// so a k x k block of pixels measures k x k. angleRad is the direction of the long side,
/// in (-pi/2, pi/2], image frame (x right, y down: positive turns from +x towards +y).
struct RotatedRect {
  float cx = 0, cy = 0;     ///< centre, pixels
  float lengthPx = 0;       ///< long side (>= widthPx)
  float widthPx = 0;        ///< short side
  float angleRad = 0;       ///< long-side direction
  float axisX = 1, axisY = 0;  ///< unit vector of the long side (cos, sin of angleRad)
  /// The four corners in order around the rectangle.
  void corners(float xs[4], float ys[4]) const;
};

/// Result of tracing one contour.
struct ContourTrace {
  int count = 0;           ///< points written
  bool truncated = false;  ///< the buffer filled before the contour closed
};

/// Traces the outer contour of the region whose pixels have value `id` in `labels`, starting
/// at (startX, startY), which must be the region's first pixel in raster order (top row,
/// left-most). Moore-neighbour tracing, clockwise on screen, 8-connected, with the
/// start-and-second-point stopping rule (as in Suzuki & Abe 1985), so one-pixel-wide parts
/// are walked out and back. Points go into `out`, at most out.size() (then truncated).
/// Outside the image counts as background. A single pixel gives one point.
ContourTrace traceOuterContour(const ImageView<const std::int32_t>& labels, std::int32_t id, int startX, int startY,
                               Span<PointI> out);
/// The same trace on a class map (0 = none), following the pixels labelled `label`. For a
/// region that is an 8-connected component of equal labels this visits exactly the points of
/// the component-map trace above: the tracer only ever tests 8-neighbours of region pixels,
/// and such a neighbour carries `label` exactly when it belongs to the same component. So the
/// colour stage traces on its 8-bit class map and never needs the 32-bit component map.
ContourTrace traceOuterContour(const ImageView<const std::uint8_t>& classMap, std::uint8_t label, int startX,
                               int startY, Span<PointI> out);
/// The same trace given the region's bounding box (x0 y0 x1 y1, inclusive): when the box keeps
/// one pixel away from every border, no probe can leave the image and the walk skips the
/// bounds tests. Same points as the overload above.
ContourTrace traceOuterContour(const ImageView<const std::uint8_t>& classMap, std::uint8_t label, int startX,
                               int startY, const int bbox[4], Span<PointI> out);

/// Douglas-Peucker simplification of a CLOSED contour with tolerance epsilonPx: the first
/// point and the point farthest from it split the loop into two chains, each simplified with
/// an explicit stack (no recursion). `keep` (>= contour size) and `stack` (>= 2 x contour
/// size pairs) are scratch. Returns the polygon's vertex count (1 or 2 for degenerate loops),
/// or, as soon as more than stopAbove vertices are kept, that count (some value > stopAbove):
/// a caller that rejects polygons of more than stopAbove vertices need not finish them.
/// Points are image coordinates (0..32767, as traced): the farthest-point scans measure in
/// 32 bits, four points a step.
int simplifyClosedContourCount(Span<const PointI> contour, float epsilonPx, Span<std::uint8_t> keep,
                               Span<std::int32_t> stack, int stopAbove = INT_MAX);

/// Minimum-area rectangle of the union of pixel squares given as per-row extents: row
/// y0 + i covers columns [rowMin[i], rowMax[i]] (rows must be non-empty: rowMin <= rowMax).
/// Builds the convex hull of the squares' corners (Andrew's monotone chain: the corners come
/// out already sorted by row) and runs rotating calipers over its edges. `hull` is scratch of
/// at least 2 x (rows + 1) + 1 points. Ties keep the first edge, so results are deterministic.
RotatedRect minAreaRectOfRows(int y0, Span<const std::int32_t> rowMin, Span<const std::int32_t> rowMax,
                              Span<PointI> hull);

}  // namespace cuboid
