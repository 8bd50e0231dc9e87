// SPDX-License-Identifier: MIT
// Grid-based Euclidean clustering (union-find over organised-grid neighbours).
#include "geometry/grid_cluster.h"

namespace cuboid {

namespace {
constexpr std::uint32_t kNoRoot = 0xFFFFFFFFu;  // no point index reaches it (capacity < 2^32)
}  // namespace

void GridClusterer::configure(std::size_t maxPoints) { parent_.init(maxPoints); }

std::uint32_t GridClusterer::find(std::uint32_t i) {
  // Path halving: every other node on the path points to its grandparent; keeps trees flat
  // without recursion (Tarjan & van Leeuwen 1984).
  while (parent_[i] != i) {
    parent_[i] = parent_[parent_[i]];
    i = parent_[i];
  }
  return i;
}

int GridClusterer::cluster(const PointGrid& grid, Span<const std::uint8_t> groups, const ClusterParams& params,
                           Span<std::int32_t> labels, Span<const std::uint32_t> members) {
  std::size_t n = grid.points.size();
  if (groups.size() < n) n = groups.size();
  if (labels.size() < n) n = labels.size();
  if (parent_.capacity() < n) n = parent_.capacity();
  // Every point starts alone; excluded points (group 0) stay alone and unlabelled.
  for (std::size_t i = 0; i < labels.size(); ++i) labels[i] = -1;
  // Sized once and written through a raw pointer: push() would check the capacity of
  // every element (n <= the capacity, above).
  parent_.resize(n);
  std::uint32_t* const parent = parent_.data();
  for (std::size_t i = 0; i < n; ++i) parent[i] = static_cast<std::uint32_t>(i);
  if (grid.width <= 0 || grid.height <= 0 || grid.cells.size() < static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(grid.height))
    return 0;
  const int r = params.radiusCells < 1 ? 1 : params.radiusCells;

  // Step 1: join each point with its "forward" neighbours (the rest of its row within r,
  // and the next r rows), so every unordered pair is looked at exactly once. The window is
  // clipped to the grid once per cell (the same cells, in the same order, as testing each
  // neighbour against the border), and rows are addressed by pointer.
  const int w = grid.width, h = grid.height;
  const std::int32_t* const cells = grid.cells.data();
  // Joins point a, in cell (gx, gy) of the row starting at rowA, with its forward neighbours.
  const auto visit = [&](const std::int32_t* const rowA, int gx, int gy, std::int32_t a) {
    const int dyMax = r < h - 1 - gy ? r : h - 1 - gy;
    const Point3f& pa = grid.points[static_cast<std::size_t>(a)];
    const std::uint8_t group = groups[static_cast<std::size_t>(a)];
    // a's root, found at its first joinable neighbour and kept current across the unions
    // below (it only changes when a's set joins one with a smaller root).
    std::uint32_t ra = kNoRoot;
    const auto join = [&](std::int32_t b) {
      if (b < 0 || static_cast<std::size_t>(b) >= n || groups[static_cast<std::size_t>(b)] != group) return;
      const Point3f& pb = grid.points[static_cast<std::size_t>(b)];
      const float ex = pa.x - pb.x, ey = pa.y - pb.y, ez = pa.z - pb.z;
      const float z = pa.z < pb.z ? pa.z : pb.z;
      const float tol = params.toleranceAt(z);
      if (!(ex * ex + ey * ey + ez * ez < tol * tol)) return;  // also rejects NaN
      if (ra == kNoRoot) ra = find(static_cast<std::uint32_t>(a));
      const std::uint32_t rb = find(static_cast<std::uint32_t>(b));
      // Union by smaller index: the root is each set's first point, which makes the
      // labelling below independent of the order of unions.
      if (ra < rb) {
        parent_[rb] = ra;
      } else if (rb < ra) {
        parent_[ra] = rb;
        ra = rb;
      }
    };
    if (r == 1) {
      // The radius the geometry stage uses, written out: the right neighbour, then the
      // three below (the same cells in the same order as the loops below).
      const bool hasLeft = gx > 0, hasRight = gx + 1 < w;
      if (hasRight) join(rowA[gx + 1]);
      if (dyMax >= 1) {
        const std::int32_t* const rowB = rowA + w;
        if (hasLeft) join(rowB[gx - 1]);
        join(rowB[gx]);
        if (hasRight) join(rowB[gx + 1]);
      }
      return;
    }
    const int dxLeft = -r > -gx ? -r : -gx;                // first dx inside the grid
    const int dxRight = r < w - 1 - gx ? r : w - 1 - gx;   // last dx inside the grid
    for (int dy = 0; dy <= dyMax; ++dy) {
      const std::int32_t* const rowB = rowA + static_cast<std::size_t>(dy) * static_cast<std::size_t>(w);
      for (int dx = dy == 0 ? 1 : dxLeft; dx <= dxRight; ++dx) join(rowB[gx + dx]);
    }
  };
  const std::size_t cellsUsed = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (grid.cellOf.size() >= n) {
    // With each point's cell known, only the points of a group are visited, not every
    // cell: most cells hold no point or one of group 0. Points numbered in cell order (as
    // the geometry stage's) are then visited in the same order as by the scan below; in
    // any order the labels would be the same (see the union).
    std::size_t rowStart = 0, rowEnd = 0;
    int gy = 0;
    const auto visitPoint = [&](std::size_t i) {
      if (groups[i] == 0) return;
      const std::size_t c = grid.cellOf[i];
      if (c >= cellsUsed || cells[c] != static_cast<std::int32_t>(i)) return;  // not in the grid
      if (c < rowStart || c >= rowEnd) {
        gy = static_cast<int>(c / static_cast<std::size_t>(w));
        rowStart = static_cast<std::size_t>(gy) * static_cast<std::size_t>(w);
        rowEnd = rowStart + static_cast<std::size_t>(w);
      }
      visit(cells + rowStart, static_cast<int>(c - rowStart), gy, static_cast<std::int32_t>(i));
    };
    // With the members listed, the points of group 0 are not even looked at (the same
    // points in the same order as the loop over all).
    if (!members.empty()) {
      for (const std::uint32_t i : members)
        if (i < n) visitPoint(i);
    } else {
      for (std::size_t i = 0; i < n; ++i) visitPoint(i);
    }
  } else {
    for (int gy = 0; gy < h; ++gy) {
      const std::int32_t* const rowA = cells + static_cast<std::size_t>(gy) * static_cast<std::size_t>(w);
      for (int gx = 0; gx < w; ++gx) {
        const std::int32_t a = rowA[gx];
        if (a < 0 || static_cast<std::size_t>(a) >= n || groups[static_cast<std::size_t>(a)] == 0) continue;
        visit(rowA, gx, gy, a);
      }
    }
  }

  // Step 2: compact labels in order of first appearance (point index order). A root is a
  // point of its set's group, so with the members listed it comes before its set's others.
  int count = 0;
  const auto labelPoint = [&](std::size_t i) {
    if (groups[i] == 0) return;
    const std::uint32_t root = find(static_cast<std::uint32_t>(i));
    if (root == i) labels[i] = count++;
    else labels[i] = labels[root];  // root < i, so already labelled
  };
  if (!members.empty() && grid.cellOf.size() >= n) {
    for (const std::uint32_t i : members)
      if (i < n) labelPoint(i);
  } else {
    for (std::size_t i = 0; i < n; ++i) labelPoint(i);
  }
  return count;
}

}  // namespace cuboid
