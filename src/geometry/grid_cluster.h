// SPDX-License-Identifier: MIT
// Euclidean clustering on the organised depth grid: union-find over pixel-grid neighbours.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/fixed_vector.h"
#include "geometry/ransac_plane.h"

namespace cuboid {

/// An organised point set: cell (gx, gy) of a width x height grid holds the index of its
/// point in `points`, or a negative value when the cell has none (kNoDepth, kOutside).
struct PointGrid {
  static constexpr std::int32_t kNoDepth = -1;  ///< depth hole or out of range
  static constexpr std::int32_t kOutside = -2;  ///< outside the ROI or the image
  int width = 0;
  int height = 0;
  Span<const std::int32_t> cells;  ///< width * height entries, row-major
  Span<const Point3f> points;
  /// Optional (empty: not known): cellOf[i] = the cell holding point i, so that clustering
  /// visits the points of a group only instead of scanning every cell.
  Span<const std::uint32_t> cellOf;
  std::int32_t at(int gx, int gy) const {
    if (gx < 0 || gy < 0 || gx >= width || gy >= height) return kOutside;
    return cells[static_cast<std::size_t>(gy) * static_cast<std::size_t>(width) + static_cast<std::size_t>(gx)];
  }
};

/// Two points are neighbours when their cells are at most `radiusCells` apart (Chebyshev
/// distance) in the grid, they carry the same non-zero group, and their 3-D distance is
/// below toleranceAt(z of the nearer point). Tolerance grows with depth because sample
/// spacing grows with z and stereo noise with z^2.
struct ClusterParams {
  int radiusCells = 1;
  float toleranceM = 0.03f;      ///< constant part
  float perMeterM = 0.0f;        ///< + this * z (grid spacing)
  float perMeter2M = 0.0f;       ///< + this * z^2 (noise)
  float toleranceAt(float z) const { return toleranceM + z * (perMeterM + z * perMeter2M); }
};

/// Connected components of the neighbour relation, in O(n * radius^2) with a union-find
/// (path halving, union by index), no recursion and no heap after configure().
class GridClusterer {
public:
  /// Sizes the work space for up to maxPoints points (set-up only).
  void configure(std::size_t maxPoints);
  /// groups[i] == 0 excludes point i. Writes labels[i] = cluster id (0.. count-1, numbered
  /// in the order of the points' first appearance, so the result is deterministic) or -1.
  /// Returns the number of clusters. Points beyond the configured size are excluded.
  /// `members` (optional, used together with grid.cellOf): every point with a non-zero group,
  /// in increasing order; only those are then visited, with the same labels as without.
  int cluster(const PointGrid& grid, Span<const std::uint8_t> groups, const ClusterParams& params,
              Span<std::int32_t> labels, Span<const std::uint32_t> members = Span<const std::uint32_t>());

private:
  std::uint32_t find(std::uint32_t i);
  FixedVector<std::uint32_t> parent_;
};

}  // namespace cuboid
