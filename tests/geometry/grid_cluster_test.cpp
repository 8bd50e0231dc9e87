// SPDX-License-Identifier: MIT
// Grid clustering against an O(n^2) reference on random organised clouds.
#include "geometry/grid_cluster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace cuboid {
namespace {

struct Cloud {
  int w = 0, h = 0;
  std::vector<std::int32_t> cells;
  std::vector<Point3f> points;
  std::vector<int> gx, gy;
  std::vector<std::uint8_t> groups;
};

// A random organised cloud: a few depth "patches" with jumps, holes, two groups.
Cloud randomCloud(std::uint64_t seed, int w, int h) {
  SplitMix64 g(seed);
  auto uni = [&g]() { return static_cast<float>(g.next() >> 40) / 16777216.0f; };
  Cloud c;
  c.w = w;
  c.h = h;
  c.cells.assign(static_cast<std::size_t>(w * h), PointGrid::kNoDepth);
  const float base[4] = {1.0f + uni(), 1.0f + uni(), 1.0f + 2 * uni(), 1.0f + 2 * uni()};
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float r = uni();
      if (r < 0.15f) continue;  // hole
      if (r < 0.18f) {
        c.cells[static_cast<std::size_t>(y * w + x)] = PointGrid::kOutside;
        continue;
      }
      const int patch = (x * 2 / w) + 2 * (y * 2 / h);
      const float z = base[patch] + 0.01f * uni();
      c.cells[static_cast<std::size_t>(y * w + x)] = static_cast<std::int32_t>(c.points.size());
      c.points.push_back(Point3f{0.01f * static_cast<float>(x) * z, 0.01f * static_cast<float>(y) * z, z});
      c.gx.push_back(x);
      c.gy.push_back(y);
      c.groups.push_back(static_cast<std::uint8_t>(uni() < 0.1f ? 0 : (uni() < 0.8f ? 1 : 2)));
    }
  }
  return c;
}

// O(n^2) reference: the same neighbour relation, connected components by repeated
// relabelling until nothing changes.
std::vector<int> referenceLabels(const Cloud& c, const ClusterParams& p) {
  const std::size_t n = c.points.size();
  std::vector<int> comp(n);
  for (std::size_t i = 0; i < n; ++i) comp[i] = static_cast<int>(i);
  auto linked = [&](std::size_t a, std::size_t b) {
    if (c.groups[a] == 0 || c.groups[a] != c.groups[b]) return false;
    if (std::abs(c.gx[a] - c.gx[b]) > p.radiusCells || std::abs(c.gy[a] - c.gy[b]) > p.radiusCells) return false;
    const Point3f& pa = c.points[a];
    const Point3f& pb = c.points[b];
    const float dx = pa.x - pb.x, dy = pa.y - pb.y, dz = pa.z - pb.z;
    const float tol = p.toleranceAt(std::min(pa.z, pb.z));
    return dx * dx + dy * dy + dz * dz < tol * tol;
  };
  bool changed = true;
  while (changed) {
    changed = false;
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b)
        if (a != b && linked(a, b) && comp[b] < comp[a]) {
          comp[a] = comp[b];
          changed = true;
        }
  }
  return comp;
}

TEST(GridClusterer, MatchesQuadraticReferenceOnRandomClouds) {
  GridClusterer clusterer;
  clusterer.configure(4000);
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const Cloud c = randomCloud(seed, 24 + static_cast<int>(seed % 5), 18 + static_cast<int>(seed % 3));
    ClusterParams p;
    p.radiusCells = 1 + static_cast<int>(seed % 3);
    p.toleranceM = 0.004f + 0.002f * static_cast<float>(seed % 4);
    p.perMeterM = 0.008f;
    PointGrid grid{c.w, c.h, Span<const std::int32_t>(c.cells.data(), c.cells.size()),
                   Span<const Point3f>(c.points.data(), c.points.size()), Span<const std::uint32_t>()};
    std::vector<std::int32_t> labels(c.points.size(), 99);
    const int count = clusterer.cluster(grid, Span<const std::uint8_t>(c.groups.data(), c.groups.size()), p,
                                        Span<std::int32_t>(labels.data(), labels.size()));
    const std::vector<int> ref = referenceLabels(c, p);
    // Same partition: points share a label iff they share a reference component.
    int refCount = 0;
    for (std::size_t i = 0; i < ref.size(); ++i)
      if (c.groups[i] != 0 && ref[i] == static_cast<int>(i)) ++refCount;
    EXPECT_EQ(count, refCount) << "seed " << seed;
    EXPECT_GT(count, 1);
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (c.groups[i] == 0) {
        EXPECT_EQ(labels[i], -1);
        continue;
      }
      ASSERT_GE(labels[i], 0);
      for (std::size_t j = i + 1; j < labels.size(); ++j) {
        if (c.groups[j] == 0) continue;
        ASSERT_EQ(labels[i] == labels[j], ref[i] == ref[j]) << "seed " << seed << " points " << i << "," << j;
      }
    }
  }
}

TEST(GridClusterer, PointCellsGiveTheSameLabelsAsTheCellScan) {
  // With cellOf the clusterer visits the points of a group only (and with the members listed,
  // looks at no other); the labels must be those of the scan over every cell, also for a grid
  // cut short (points of rows past its height).
  GridClusterer clusterer;
  clusterer.configure(4000);
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const Cloud c = randomCloud(seed + 100, 22 + static_cast<int>(seed % 4), 16 + static_cast<int>(seed % 3));
    std::vector<std::uint32_t> cellOf(c.points.size());
    for (std::size_t i = 0; i < c.points.size(); ++i)
      cellOf[i] = static_cast<std::uint32_t>(c.gy[i] * c.w + c.gx[i]);
    ClusterParams p;
    p.radiusCells = 1 + static_cast<int>(seed % 3);
    p.toleranceM = 0.004f + 0.002f * static_cast<float>(seed % 4);
    p.perMeterM = 0.008f;
    const int h = c.h - static_cast<int>(seed % 2) * 3;
    PointGrid grid{c.w, h, Span<const std::int32_t>(c.cells.data(), c.cells.size()),
                   Span<const Point3f>(c.points.data(), c.points.size()), Span<const std::uint32_t>()};
    const Span<const std::uint8_t> groups(c.groups.data(), c.groups.size());
    std::vector<std::int32_t> scan(c.points.size()), viaCells(c.points.size());
    const int nScan = clusterer.cluster(grid, groups, p, Span<std::int32_t>(scan.data(), scan.size()));
    grid.cellOf = Span<const std::uint32_t>(cellOf.data(), cellOf.size());
    const int nCells = clusterer.cluster(grid, groups, p, Span<std::int32_t>(viaCells.data(), viaCells.size()));
    EXPECT_EQ(nScan, nCells) << "seed " << seed;
    EXPECT_EQ(scan, viaCells) << "seed " << seed;
    // The members (the points of a non-zero group, in order) visited alone: the same labels.
    std::vector<std::uint32_t> members;
    for (std::size_t i = 0; i < c.points.size(); ++i)
      if (c.groups[i] != 0) members.push_back(static_cast<std::uint32_t>(i));
    std::vector<std::int32_t> viaMembers(c.points.size(), 7);
    const int nMembers = clusterer.cluster(grid, groups, p, Span<std::int32_t>(viaMembers.data(), viaMembers.size()),
                                           Span<const std::uint32_t>(members.data(), members.size()));
    EXPECT_EQ(nScan, nMembers) << "seed " << seed;
    EXPECT_EQ(scan, viaMembers) << "seed " << seed;
  }
}

TEST(GridClusterer, LabelsInOrderOfFirstAppearanceAndCapacityHonoured) {
  Cloud c = randomCloud(77, 20, 20);
  GridClusterer small;
  small.configure(c.points.size() / 2);  // half the points do not fit: they stay -1
  ClusterParams p;
  PointGrid grid{c.w, c.h, Span<const std::int32_t>(c.cells.data(), c.cells.size()),
                 Span<const Point3f>(c.points.data(), c.points.size()), Span<const std::uint32_t>()};
  std::vector<std::int32_t> labels(c.points.size());
  const int count = small.cluster(grid, Span<const std::uint8_t>(c.groups.data(), c.groups.size()), p,
                                  Span<std::int32_t>(labels.data(), labels.size()));
  int next = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (i >= c.points.size() / 2) {
      EXPECT_EQ(labels[i], -1);
      continue;
    }
    if (labels[i] == next) ++next;
    EXPECT_LT(labels[i], next);
  }
  EXPECT_EQ(next, count);
  // Empty grid: no clusters, no crash.
  PointGrid empty;
  EXPECT_EQ(small.cluster(empty, Span<const std::uint8_t>(), p, Span<std::int32_t>()), 0);
}

}  // namespace
}  // namespace cuboid
