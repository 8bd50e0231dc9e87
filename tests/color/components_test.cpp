// SPDX-License-Identifier: MIT
// Components, contours and rectangles against slow references (flood fill, brute force).
#include "color/components.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "color/contour.h"
#include "color_test_util.h"
#include "reference_impls.h"

namespace cuboid {
namespace {

// A w x h class map held both as an Image (for the labeller) and a flat vector (reference).
struct Grid {
  int w, h;
  std::vector<std::uint8_t> cls;
  Image<std::uint8_t> img;
  Grid(int width, int height) : w(width), h(height), cls(static_cast<std::size_t>(width * height), 0), img(width, height) {}
  void set(int x, int y, std::uint8_t c) { cls[static_cast<std::size_t>(y * w + x)] = c; }
  std::uint8_t get(int x, int y) const { return cls[static_cast<std::size_t>(y * w + x)]; }
  void sync() {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) img.at(x, y) = get(x, y);
  }
};

// Random blobs: a density-controlled noise of `classes` labels, optionally smoothed so that
// regions of all sizes appear, touching every border.
Grid randomGrid(int w, int h, int classes, int percent, bool smooth, std::uint64_t seed) {
  Grid g(w, h);
  test::SplitMix64 rng(seed);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (rng.below(100) < percent) g.set(x, y, static_cast<std::uint8_t>(1 + rng.below(classes)));
  if (smooth) {
    Grid s(w, h);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        int count[8] = {};
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            if (x + dx >= 0 && y + dy >= 0 && x + dx < w && y + dy < h) ++count[g.get(x + dx, y + dy)];
        int best = 0;
        for (int c = 1; c <= classes; ++c)
          if (count[c] > count[best]) best = c;
        s.set(x, y, static_cast<std::uint8_t>(best));
      }
    }
    g.cls = s.cls;
  }
  g.sync();
  return g;
}

void expectMatchesFloodFill(Grid& g, int minArea) {
  ComponentLabeler lab;
  ASSERT_TRUE(lab.configure(g.w, g.h, g.w * g.h).isOk());
  const ComponentLabeler::Counts counts = lab.label(g.img.view().asConst(), minArea);
  int regions = 0;
  const std::vector<int> ref = test::floodFillReference(g.cls, g.w, g.h, regions);
  ASSERT_EQ(counts.found, regions);
  // Reference stats and the id each reference region should get (raster order among kept).
  std::vector<int> area(static_cast<std::size_t>(regions), 0);
  for (int id : ref)
    if (id >= 0) ++area[static_cast<std::size_t>(id)];
  std::vector<int> want(static_cast<std::size_t>(regions), -1);
  int kept = 0, small = 0;
  for (int r = 0; r < regions; ++r) {
    if (area[static_cast<std::size_t>(r)] >= minArea) want[static_cast<std::size_t>(r)] = kept++;
    else ++small;
  }
  EXPECT_EQ(counts.small, small);
  EXPECT_EQ(counts.dropped, 0);
  ASSERT_EQ(lab.components().size(), static_cast<std::size_t>(kept));
  std::vector<ComponentStats> st(static_cast<std::size_t>(kept));
  for (auto& s : st) {
    s.bbox[0] = s.bbox[1] = 1 << 30;
    s.bbox[2] = s.bbox[3] = -1;
  }
  for (int y = 0; y < g.h; ++y) {
    for (int x = 0; x < g.w; ++x) {
      const int r = ref[static_cast<std::size_t>(y * g.w + x)];
      const int id = r < 0 ? -1 : want[static_cast<std::size_t>(r)];
      ASSERT_EQ(lab.componentMap().at(x, y), id) << "at " << x << "," << y;
      if (id < 0) continue;
      ComponentStats& s = st[static_cast<std::size_t>(id)];
      if (s.areaPx == 0) {
        s.startX = x;
        s.startY = y;
        s.classId = g.get(x, y) - 1;
      }
      ++s.areaPx;
      s.sumX += x;
      s.sumY += y;
      s.sumXX += x * x;
      s.sumYY += y * y;
      s.sumXY += x * y;
      s.bbox[0] = std::min(s.bbox[0], x);
      s.bbox[1] = std::min(s.bbox[1], y);
      s.bbox[2] = std::max(s.bbox[2], x);
      s.bbox[3] = std::max(s.bbox[3], y);
    }
  }
  // The runs the colour stage reads instead of the map: per row, the pixels of each run with
  // an id are exactly the map's pixels of that id, runs sorted, disjoint and of one class.
  for (int y = 0; y < g.h; ++y) {
    std::vector<int> fromRuns(static_cast<std::size_t>(g.w), -1);
    const Span<const ComponentLabeler::Run> runs = lab.rowRuns(y);
    const Span<const std::int32_t> ids = lab.rowRunIds(y);
    ASSERT_EQ(runs.size(), ids.size());
    int lastX1 = -1;
    for (std::size_t r = 0; r < runs.size(); ++r) {
      ASSERT_GT(static_cast<int>(runs[r].x0), lastX1) << "row " << y;
      ASSERT_LE(runs[r].x0, runs[r].x1);
      lastX1 = runs[r].x1;
      for (int x = runs[r].x0; x <= runs[r].x1; ++x) {
        ASSERT_EQ(g.get(x, y), runs[r].cls) << "at " << x << "," << y;
        fromRuns[static_cast<std::size_t>(x)] = ids[r];
      }
    }
    for (int x = 0; x < g.w; ++x) ASSERT_EQ(fromRuns[static_cast<std::size_t>(x)], lab.componentMap().at(x, y)) << x << "," << y;
  }
  for (int i = 0; i < kept; ++i) {
    const ComponentStats& a = lab.components()[static_cast<std::size_t>(i)];
    const ComponentStats& b = st[static_cast<std::size_t>(i)];
    ASSERT_EQ(a.id, i);
    ASSERT_EQ(a.classId, b.classId);
    ASSERT_EQ(a.areaPx, b.areaPx);
    ASSERT_EQ(a.startX, b.startX);
    ASSERT_EQ(a.startY, b.startY);
    for (int k = 0; k < 4; ++k) ASSERT_EQ(a.bbox[k], b.bbox[k]);
    ASSERT_EQ(a.sumX, b.sumX);
    ASSERT_EQ(a.sumY, b.sumY);
    ASSERT_EQ(a.sumXX, b.sumXX);
    ASSERT_EQ(a.sumYY, b.sumYY);
    ASSERT_EQ(a.sumXY, b.sumXY);
  }
}

TEST(Components, MatchFloodFillOnRandomMasks) {
  std::uint64_t seed = 1;
  for (int classes : {1, 3}) {
    for (int percent : {10, 45, 70, 95}) {
      for (bool smooth : {false, true}) {
        Grid g = randomGrid(37 + percent % 7, 23 + classes, classes, percent, smooth, seed++);
        expectMatchesFloodFill(g, 1);
        expectMatchesFloodFill(g, 5);
      }
    }
  }
}

// Two labellings that must agree: the same counts, components (area, moments, box) and runs.
void expectSameLabelling(const ComponentLabeler& a, const ComponentLabeler::Counts& ca, const ComponentLabeler& b,
                         const ComponentLabeler::Counts& cb, int height) {
  EXPECT_EQ(ca.found, cb.found);
  EXPECT_EQ(ca.small, cb.small);
  ASSERT_EQ(a.components().size(), b.components().size());
  EXPECT_GT(b.components().size(), 0u);
  for (std::size_t i = 0; i < a.components().size(); ++i) {
    EXPECT_EQ(a.components()[i].areaPx, b.components()[i].areaPx);
    EXPECT_EQ(a.components()[i].sumXX, b.components()[i].sumXX);
    EXPECT_EQ(a.components()[i].sumXY, b.components()[i].sumXY);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(a.components()[i].bbox[k], b.components()[i].bbox[k]);
  }
  for (int y = 0; y < height; ++y) {
    ASSERT_EQ(a.rowRuns(y).size(), b.rowRuns(y).size()) << "row " << y;
    for (std::size_t r = 0; r < a.rowRuns(y).size(); ++r) {
      EXPECT_EQ(a.rowRuns(y)[r].x0, b.rowRuns(y)[r].x0);
      EXPECT_EQ(a.rowRuns(y)[r].x1, b.rowRuns(y)[r].x1);
    }
  }
}

// A row window reads only its rows: the same as labelling the map with every other row
// cleared (colour step 3e labels only the rows of its textured regions' boxes).
TEST(Components, ARowWindowIsTheMapWithTheOtherRowsEmpty) {
  std::uint64_t seed = 40;
  const int windows[4][2] = {{0, 0}, {3, 11}, {7, -1}, {-5, 200}};
  for (const auto& window : windows) {
    Grid g = randomGrid(41, 19, 2, 60, true, seed++);
    Grid cleared(g.w, g.h);
    const int first = std::max(0, window[0]), last = window[1] < 0 ? g.h - 1 : std::min(g.h - 1, window[1]);
    for (int y = 0; y < g.h; ++y)
      for (int x = 0; x < g.w; ++x)
        cleared.img.at(x, y) = y < first || y > last ? std::uint8_t{0} : g.img.at(x, y);
    ComponentLabeler a, b;
    ASSERT_TRUE(a.configure(g.w, g.h, g.w * g.h).isOk());
    ASSERT_TRUE(b.configure(g.w, g.h, g.w * g.h).isOk());
    const ComponentLabeler::Counts ca = a.label(g.img.view().asConst(), 3, window[0], window[1]);
    const ComponentLabeler::Counts cb = b.label(cleared.img.view().asConst(), 3);
    expectSameLabelling(a, ca, b, cb, g.h);
  }
}

// Column spans read only their columns: the same as labelling the map with every column
// outside them cleared (the colour stage passes labelImage's spans, and step 3e its boxes').
// Spans start and end anywhere, also on the row's first or last column, past either border
// (clipped) or empty, on maps wide enough that a row takes several 16-label steps.
TEST(Components, ColumnSpansAreTheMapWithTheOtherColumnsEmpty) {
  std::uint64_t seed = 70;
  for (int w : {5, 16, 17, 40, 77}) {
    Grid g = randomGrid(w, 21, 3, 55, true, seed++);
    test::SplitMix64 rng(seed++);
    std::vector<RowSpan> spans(static_cast<std::size_t>(g.h));
    Grid cleared(g.w, g.h);
    for (int y = 0; y < g.h; ++y) {
      RowSpan& s = spans[static_cast<std::size_t>(y)];
      s.x0 = static_cast<std::int32_t>(rng.below(w + 4)) - 2;
      s.x1 = s.x0 + static_cast<std::int32_t>(rng.below(w + 4));
      if (y % 5 == 0) s = RowSpan{0, w};
      if (y % 7 == 3) s = RowSpan{w / 2, w / 2};
      for (int x = 0; x < w; ++x)
        cleared.img.at(x, y) = x >= s.x0 && x < s.x1 ? g.img.at(x, y) : std::uint8_t{0};
    }
    ComponentLabeler a, b;
    ASSERT_TRUE(a.configure(g.w, g.h, g.w * g.h).isOk());
    ASSERT_TRUE(b.configure(g.w, g.h, g.w * g.h).isOk());
    const ComponentLabeler::Counts ca = a.label(g.img.view().asConst(), 2, 0, -1, spans.data());
    const ComponentLabeler::Counts cb = b.label(cleared.img.view().asConst(), 2);
    SCOPED_TRACE(testing::Message() << "w " << w);
    expectSameLabelling(a, ca, b, cb, g.h);
  }
}

// A labeller configured for runs of at least 3 pixels (colour step 3e's opened masks) holds
// a third of the run table. On maps that keep the promise it finds what the full one does;
// on one that breaks it (every pixel its own run) it stops at the row that would not fit,
// says so, and writes nothing beyond its table (the sanitizer run checks that).
TEST(Components, AShortRunTableForLongRunsNeverOverflows) {
  const int w = 61, h = 23;
  Grid g(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) g.set(x, y, static_cast<std::uint8_t>(((x / 3) + (y / 5)) % 3));  // runs of 3+
  g.sync();
  ComponentLabeler full, third;
  ASSERT_TRUE(full.configure(w, h, w * h).isOk());
  ASSERT_TRUE(third.configure(w, h, w * h, 3).isOk());
  const ComponentLabeler::Counts a = full.label(g.img.view().asConst(), 1);
  const ComponentLabeler::Counts b = third.label(g.img.view().asConst(), 1);
  EXPECT_FALSE(b.truncated);
  EXPECT_EQ(a.found, b.found);
  ASSERT_EQ(full.components().size(), third.components().size());
  for (std::size_t i = 0; i < full.components().size(); ++i) EXPECT_EQ(full.components()[i].areaPx, third.components()[i].areaPx);
  Grid checker(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) checker.set(x, y, static_cast<std::uint8_t>(1 + (x + y) % 2));  // runs of 1
  checker.sync();
  const ComponentLabeler::Counts c = third.label(checker.img.view().asConst(), 1);
  EXPECT_TRUE(c.truncated);
  int rowsRead = 0;
  for (int y = 0; y < h; ++y) rowsRead += third.rowRuns(y).empty() ? 0 : 1;
  EXPECT_GT(rowsRead, 0);
  EXPECT_LT(rowsRead, h);
  EXPECT_EQ(third.components().size(), static_cast<std::size_t>(c.found));
  EXPECT_FALSE(third.configure(w, h, 10, 0).isOk());
}

TEST(Components, FullFrameBlobAndEdgeCases) {
  Grid full(64, 48);
  std::fill(full.cls.begin(), full.cls.end(), 2);
  full.sync();
  expectMatchesFloodFill(full, 1);
  ComponentLabeler lab;
  ASSERT_TRUE(lab.configure(64, 48, 4).isOk());
  EXPECT_EQ(lab.label(full.img.view().asConst(), 1).found, 1);
  ASSERT_EQ(lab.components().size(), 1u);
  EXPECT_EQ(lab.components()[0].areaPx, 64 * 48);
  EXPECT_EQ(lab.components()[0].bbox[2], 63);
  EXPECT_EQ(lab.components()[0].bbox[3], 47);
  // 1x1 images, set and unset.
  Grid one(1, 1);
  expectMatchesFloodFill(one, 1);
  one.set(0, 0, 1);
  one.sync();
  expectMatchesFloodFill(one, 1);
  // A single row and a single column.
  Grid row = randomGrid(50, 1, 2, 60, false, 99);
  expectMatchesFloodFill(row, 1);
  Grid col = randomGrid(1, 50, 2, 60, false, 98);
  expectMatchesFloodFill(col, 1);
  // A checkerboard: every pixel its own run, all one 8-connected region per class colour.
  Grid chk(31, 17);
  for (int y = 0; y < chk.h; ++y)
    for (int x = 0; x < chk.w; ++x) chk.set(x, y, static_cast<std::uint8_t>(((x + y) & 1) + 1));
  chk.sync();
  expectMatchesFloodFill(chk, 1);
}

TEST(Components, NarrowAndOddWidthsMatchFloodFill) {
  // Widths below eight use only the label-at-a-time run scan; 8..19 mix the eight-label words
  // with a tail of every length.
  std::uint64_t seed = 500;
  for (int w = 1; w <= 19; ++w) {
    for (int percent : {30, 80}) {
      Grid g = randomGrid(w, 13, 3, percent, w % 2 == 0, seed++);
      expectMatchesFloodFill(g, 1);
    }
  }
}

TEST(Components, MapIsPaintedOnDemandForTheLastFrame) {
  // The map is painted lazily from the runs; it must always show the last label() call,
  // however many frames went by unread, and rows painted earlier must be cleared.
  Grid a = randomGrid(45, 30, 2, 70, true, 71), b = randomGrid(45, 30, 2, 40, true, 72);
  Grid c = randomGrid(45, 30, 3, 85, false, 73);
  ComponentLabeler lab, fresh;
  ASSERT_TRUE(lab.configure(45, 30, 2000).isOk());
  ASSERT_TRUE(fresh.configure(45, 30, 2000).isOk());
  (void)lab.label(a.img.view().asConst(), 3);
  (void)lab.componentMap();
  (void)lab.label(b.img.view().asConst(), 1);
  (void)lab.label(c.img.view().asConst(), 2);
  (void)fresh.label(c.img.view().asConst(), 2);
  int painted = 0;
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 45; ++x) {
      ASSERT_EQ(lab.componentMap().at(x, y), fresh.componentMap().at(x, y)) << x << "," << y;
      painted += lab.componentMap().at(x, y) >= 0;
    }
  }
  EXPECT_GT(painted, 100);
  // A map of the wrong size leaves no regions: no runs, and a map of -1 only.
  Image<std::uint8_t> other(44, 30);
  EXPECT_EQ(lab.label(other.view().asConst(), 1).found, 0);
  for (int y = 0; y < 30; ++y) {
    EXPECT_EQ(lab.rowRuns(y).size(), 0u);
    for (int x = 0; x < 45; ++x) ASSERT_EQ(lab.componentMap().at(x, y), -1) << x << "," << y;
  }
}

TEST(Components, DifferentClassesNeverJoin) {
  Grid g(10, 3);
  for (int x = 0; x < 10; ++x) g.set(x, 1, static_cast<std::uint8_t>(x < 5 ? 1 : 2));
  g.sync();
  ComponentLabeler lab;
  ASSERT_TRUE(lab.configure(10, 3, 8).isOk());
  EXPECT_EQ(lab.label(g.img.view().asConst(), 1).found, 2);
  ASSERT_EQ(lab.components().size(), 2u);
  EXPECT_EQ(lab.components()[0].classId, 0);
  EXPECT_EQ(lab.components()[1].classId, 1);
}

TEST(Components, CapacityReachedExactly) {
  // Five isolated pixels in raster order.
  Grid g(20, 3);
  for (int i = 0; i < 5; ++i) g.set(2 + 4 * i, 1, 1);
  g.sync();
  ComponentLabeler lab;
  ASSERT_TRUE(lab.configure(20, 3, 5).isOk());
  ComponentLabeler::Counts c = lab.label(g.img.view().asConst(), 1);
  EXPECT_EQ(c.found, 5);
  EXPECT_EQ(c.dropped, 0);
  EXPECT_EQ(lab.components().size(), 5u);
  ASSERT_TRUE(lab.configure(20, 3, 4).isOk());
  c = lab.label(g.img.view().asConst(), 1);
  EXPECT_EQ(c.dropped, 1);
  EXPECT_EQ(lab.components().size(), 4u);
  EXPECT_EQ(lab.componentMap().at(18, 1), -1);  // the last in raster order is the one dropped
  EXPECT_EQ(lab.componentMap().at(14, 1), 3);
}

TEST(Components, RejectsBadSizes) {
  ComponentLabeler lab;
  EXPECT_EQ(lab.configure(0, 5, 1).code(), Errc::InvalidArgument);
  EXPECT_EQ(lab.configure(5, 5, 0).code(), Errc::InvalidArgument);
  EXPECT_EQ(lab.configure(40000, 5, 1).code(), Errc::OutOfRange);
  // A map of another size is ignored, not read out of bounds.
  ASSERT_TRUE(lab.configure(8, 8, 4).isOk());
  Image<std::uint8_t> other(9, 8);
  EXPECT_EQ(lab.label(other.view().asConst(), 1).found, 0);
}

TEST(Components, OrientationFromMoments) {
  Image<Rgb8> img(100, 100);
  test::paintRotatedRect(img, 50, 50, 60, 10, 0.7, Rgb8{1, 1, 1});
  Image<std::uint8_t> cls(100, 100);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) cls.at(x, y) = img.at(x, y).r;
  ComponentLabeler lab;
  ASSERT_TRUE(lab.configure(100, 100, 4).isOk());
  (void)lab.label(cls.view().asConst(), 1);
  ASSERT_EQ(lab.components().size(), 1u);
  EXPECT_NEAR(lab.components()[0].orientationRad(), 0.7, 0.01);
  EXPECT_NEAR(lab.components()[0].centroidX(), 50, 0.2);
}

// ---- Contours ----------------------------------------------------------------------------

// Region pixels 4-adjacent to the background that is connected to the outside of the image.
std::set<std::pair<int, int>> outerBoundaryReference(const ImageView<const std::int32_t>& map, int id) {
  const int w = map.width, h = map.height;
  // Pad by one so "outside" is one 4-connected background region.
  std::vector<std::uint8_t> outside(static_cast<std::size_t>((w + 2) * (h + 2)), 0);
  auto inRegion = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && map.at(x, y) == id; };
  std::vector<std::pair<int, int>> stack{{-1, -1}};
  outside[0] = 1;
  while (!stack.empty()) {
    auto [x, y] = stack.back();
    stack.pop_back();
    const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int nx = x + dx[k], ny = y + dy[k];
      if (nx < -1 || ny < -1 || nx > w || ny > h) continue;
      std::uint8_t& o = outside[static_cast<std::size_t>((ny + 1) * (w + 2) + nx + 1)];
      if (o || inRegion(nx, ny)) continue;
      o = 1;
      stack.push_back({nx, ny});
    }
  }
  std::set<std::pair<int, int>> b;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!inRegion(x, y)) continue;
      const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k)
        if (outside[static_cast<std::size_t>((y + dy[k] + 1) * (w + 2) + x + dx[k] + 1)]) b.insert({x, y});
    }
  }
  return b;
}

TEST(Contour, VisitsExactlyTheOuterBoundary) {
  std::uint64_t seed = 100;
  int checked = 0, interior = 0;
  for (int percent : {40, 60, 85}) {
    for (int rep = 0; rep < 4; ++rep) {
      Grid g = randomGrid(41, 29, 2, percent, rep % 2 == 0, seed++);
      ComponentLabeler lab;
      ASSERT_TRUE(lab.configure(g.w, g.h, g.w * g.h).isOk());
      (void)lab.label(g.img.view().asConst(), 1);
      std::vector<PointI> buf(4 * static_cast<std::size_t>(g.w * g.h) + 8);
      for (const ComponentStats& c : lab.components()) {
        const ContourTrace t = traceOuterContour(lab.componentMap(), c.id, c.startX, c.startY,
                                                 Span<PointI>(buf.data(), buf.size()));
        ASSERT_FALSE(t.truncated);
        std::set<std::pair<int, int>> got;
        for (int i = 0; i < t.count; ++i) {
          got.insert({buf[static_cast<std::size_t>(i)].x, buf[static_cast<std::size_t>(i)].y});
          const PointI a = buf[static_cast<std::size_t>(i)], b = buf[static_cast<std::size_t>((i + 1) % t.count)];
          if (t.count > 1) {
            ASSERT_LE(std::abs(a.x - b.x), 1);
            ASSERT_LE(std::abs(a.y - b.y), 1);
          }
        }
        ASSERT_EQ(got, outerBoundaryReference(lab.componentMap(), c.id)) << "component " << c.id;
        // The class-map trace (what the colour stage runs) gives the very same point sequence.
        std::vector<PointI> buf2(buf.size());
        const ContourTrace t2 = traceOuterContour(g.img.view().asConst(), static_cast<std::uint8_t>(c.classId + 1),
                                                  c.startX, c.startY, Span<PointI>(buf2.data(), buf2.size()));
        ASSERT_EQ(t2.count, t.count);
        ASSERT_FALSE(t2.truncated);
        for (int i = 0; i < t.count; ++i) {
          ASSERT_EQ(buf2[static_cast<std::size_t>(i)].x, buf[static_cast<std::size_t>(i)].x) << "component " << c.id;
          ASSERT_EQ(buf2[static_cast<std::size_t>(i)].y, buf[static_cast<std::size_t>(i)].y) << "component " << c.id;
        }
        // And so does the trace given the bounding box (unchecked probes when it is interior).
        const ContourTrace t3 = traceOuterContour(g.img.view().asConst(), static_cast<std::uint8_t>(c.classId + 1),
                                                  c.startX, c.startY, c.bbox, Span<PointI>(buf2.data(), buf2.size()));
        ASSERT_EQ(t3.count, t.count);
        ASSERT_FALSE(t3.truncated);
        for (int i = 0; i < t.count; ++i) {
          ASSERT_EQ(buf2[static_cast<std::size_t>(i)].x, buf[static_cast<std::size_t>(i)].x) << "component " << c.id;
          ASSERT_EQ(buf2[static_cast<std::size_t>(i)].y, buf[static_cast<std::size_t>(i)].y) << "component " << c.id;
        }
        interior += c.bbox[0] >= 1 && c.bbox[1] >= 1 && c.bbox[2] <= g.w - 2 && c.bbox[3] <= g.h - 2;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 50);
  EXPECT_GT(interior, 10);
}

TEST(Contour, RectangleAndSinglePixel) {
  Image<std::int32_t> map(12, 9);
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 12; ++x) map.at(x, y) = (x >= 2 && x <= 9 && y >= 3 && y <= 7) ? 5 : -1;
  std::vector<PointI> buf(200);
  ContourTrace t = traceOuterContour(map.view().asConst(), 5, 2, 3, Span<PointI>(buf.data(), buf.size()));
  EXPECT_EQ(t.count, 2 * (8 + 5) - 4);
  std::vector<std::uint8_t> keep(200);
  std::vector<std::int32_t> stack(800);
  EXPECT_EQ(simplifyClosedContourCount(Span<const PointI>(buf.data(), static_cast<std::size_t>(t.count)), 1.0f,
                                       Span<std::uint8_t>(keep.data(), keep.size()),
                                       Span<std::int32_t>(stack.data(), stack.size())),
            4);
  // Truncation at capacity, exactly: a buffer of count points is enough, count-1 is not.
  const int full = t.count;
  t = traceOuterContour(map.view().asConst(), 5, 2, 3, Span<PointI>(buf.data(), static_cast<std::size_t>(full)));
  EXPECT_FALSE(t.truncated);
  t = traceOuterContour(map.view().asConst(), 5, 2, 3, Span<PointI>(buf.data(), static_cast<std::size_t>(full - 1)));
  EXPECT_TRUE(t.truncated);
  EXPECT_EQ(t.count, full - 1);
  // A single pixel.
  map.at(0, 0) = 7;
  t = traceOuterContour(map.view().asConst(), 7, 0, 0, Span<PointI>(buf.data(), buf.size()));
  EXPECT_EQ(t.count, 1);
  EXPECT_FALSE(t.truncated);
}

TEST(Contour, ZigzagNeedsManyVertices) {
  // A comb: the outline of grass-like texture.
  Image<std::int32_t> map(60, 20);
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 60; ++x) map.at(x, y) = (y >= 12 || (x % 6 < 2 && y >= 2)) ? 1 : -1;
  std::vector<PointI> buf(1000);
  const ContourTrace t = traceOuterContour(map.view().asConst(), 1, 0, 2, Span<PointI>(buf.data(), buf.size()));
  std::vector<std::uint8_t> keep(1000);
  std::vector<std::int32_t> stack(4000);
  const int v = simplifyClosedContourCount(Span<const PointI>(buf.data(), static_cast<std::size_t>(t.count)), 3.0f,
                                           Span<std::uint8_t>(keep.data(), keep.size()),
                                           Span<std::int32_t>(stack.data(), stack.size()));
  EXPECT_GT(v, 16);
  // Stopping once past a limit: some count above it, and the full count whenever that is
  // within the limit.
  for (int stop = 3; stop <= v + 2; ++stop) {
    const int got = simplifyClosedContourCount(Span<const PointI>(buf.data(), static_cast<std::size_t>(t.count)), 3.0f,
                                               Span<std::uint8_t>(keep.data(), keep.size()),
                                               Span<std::int32_t>(stack.data(), stack.size()), stop);
    if (v <= stop) {
      EXPECT_EQ(got, v) << stop;
    } else {
      EXPECT_GT(got, stop) << stop;
      EXPECT_LE(got, v) << stop;
    }
  }
}

// ---- Minimum-area rectangle ----------------------------------------------------------------

// Brute force: every direction of an edge between any two pixel corners of the region's
// hull candidates (all corners), area of the bounding box in that frame.
double bruteMinArea(const std::vector<std::pair<int, int>>& pix) {
  std::vector<std::pair<double, double>> pts;
  for (auto [x, y] : pix)
    for (double dx : {-0.5, 0.5})
      for (double dy : {-0.5, 0.5}) pts.push_back({x + dx, y + dy});
  // Hull by gift wrapping-free approach: test all pairs as edge directions (O(n^2) dirs).
  double best = 1e30;
  std::vector<std::pair<double, double>> ext;
  {
    // Keep only per-row extreme corners to bound the cost.
    std::map<double, std::pair<double, double>> rows;
    for (auto [x, y] : pts) {
      auto it = rows.find(y);
      if (it == rows.end()) rows[y] = {x, x};
      else it->second = {std::min(it->second.first, x), std::max(it->second.second, x)};
    }
    for (auto& [y, r] : rows) {
      ext.push_back({r.first, y});
      ext.push_back({r.second, y});
    }
  }
  for (std::size_t i = 0; i < ext.size(); ++i) {
    for (std::size_t j = i + 1; j < ext.size(); ++j) {
      double ux = ext[j].first - ext[i].first, uy = ext[j].second - ext[i].second;
      const double l = std::hypot(ux, uy);
      if (l == 0) continue;
      ux /= l;
      uy /= l;
      double a0 = 1e30, a1 = -1e30, b0 = 1e30, b1 = -1e30;
      for (auto [x, y] : ext) {
        const double a = x * ux + y * uy, b = -x * uy + y * ux;
        a0 = std::min(a0, a);
        a1 = std::max(a1, a);
        b0 = std::min(b0, b);
        b1 = std::max(b1, b);
      }
      best = std::min(best, (a1 - a0) * (b1 - b0));
    }
  }
  return best;
}

TEST(MinAreaRect, MatchesBruteForceAndContainsTheRegion) {
  test::SplitMix64 rng(5);
  int checked = 0;
  for (int rep = 0; rep < 40; ++rep) {
    Image<Rgb8> img(70, 60);
    const double len = 5 + rng.below(50), wid = 1 + rng.below(20), ang = (rng.below(2000) - 1000) / 600.0;
    test::paintRotatedRect(img, 35 + rng.below(5), 30 + rng.below(5), len, wid, ang, Rgb8{1, 1, 1});
    if (rep % 3 == 0) test::paintRotatedRect(img, 30, 25, 8, 8, 0.3, Rgb8{1, 1, 1});  // a bump
    std::vector<std::pair<int, int>> pix;
    int y0 = 1 << 30, y1 = -1;
    for (int y = 0; y < 60; ++y)
      for (int x = 0; x < 70; ++x)
        if (img.at(x, y).r) {
          pix.push_back({x, y});
          y0 = std::min(y0, y);
          y1 = std::max(y1, y);
        }
    if (pix.empty()) continue;
    std::vector<std::int32_t> mn(static_cast<std::size_t>(y1 - y0 + 1), 1 << 30), mx(mn.size(), -1);
    for (auto [x, y] : pix) {
      mn[static_cast<std::size_t>(y - y0)] = std::min(mn[static_cast<std::size_t>(y - y0)], x);
      mx[static_cast<std::size_t>(y - y0)] = std::max(mx[static_cast<std::size_t>(y - y0)], x);
    }
    bool rowsOk = true;  // the rectangle routine needs every row non-empty (connected regions)
    for (std::size_t i = 0; i < mn.size(); ++i) rowsOk = rowsOk && mn[i] <= mx[i];
    if (!rowsOk) continue;
    std::vector<PointI> hull(4 * (mn.size() + 1) + 1);
    const RotatedRect r = minAreaRectOfRows(y0, Span<const std::int32_t>(mn.data(), mn.size()),
                                            Span<const std::int32_t>(mx.data(), mx.size()),
                                            Span<PointI>(hull.data(), hull.size()));
    const double rl = r.lengthPx, rw = r.widthPx, rcx = r.cx, rcy = r.cy, ax = r.axisX, ay = r.axisY;
    const double area = rl * rw;
    EXPECT_NEAR(area, bruteMinArea(pix), 1e-3 * area + 1e-3) << "rep " << rep;
    ++checked;
    EXPECT_GE(r.lengthPx, r.widthPx);
    EXPECT_GT(r.angleRad, -1.5707964f);
    EXPECT_LE(r.angleRad, 1.5707964f);
    EXPECT_NEAR(std::cos(static_cast<double>(r.angleRad)), ax, 1e-5);
    // Every pixel corner lies inside the rectangle (small tolerance for float rounding).
    for (auto [x, y] : pix) {
      for (double dx : {-0.5, 0.5}) {
        for (double dy : {-0.5, 0.5}) {
          const double px = x + dx - rcx, py = y + dy - rcy;
          const double u = px * ax + py * ay, v = -px * ay + py * ax;
          ASSERT_LE(std::fabs(u), rl / 2 + 1e-3);
          ASSERT_LE(std::fabs(v), rw / 2 + 1e-3);
        }
      }
    }
  }
  EXPECT_GE(checked, 30);
}

TEST(MinAreaRect, AxisAlignedBlockIsExact) {
  std::vector<std::int32_t> mn(4, 10), mx(4, 19);
  std::vector<PointI> hull(4 * 5 + 1);
  const RotatedRect r = minAreaRectOfRows(7, Span<const std::int32_t>(mn.data(), 4), Span<const std::int32_t>(mx.data(), 4),
                                          Span<PointI>(hull.data(), hull.size()));
  EXPECT_FLOAT_EQ(r.lengthPx, 10);
  EXPECT_FLOAT_EQ(r.widthPx, 4);
  EXPECT_FLOAT_EQ(r.cx, 14.5f);
  EXPECT_FLOAT_EQ(r.cy, 8.5f);
  EXPECT_FLOAT_EQ(r.angleRad, 0);
  // A single pixel is a 1 x 1 square.
  std::vector<std::int32_t> one{3};
  const RotatedRect p = minAreaRectOfRows(2, Span<const std::int32_t>(one.data(), 1), Span<const std::int32_t>(one.data(), 1),
                                          Span<PointI>(hull.data(), hull.size()));
  EXPECT_FLOAT_EQ(p.lengthPx, 1);
  EXPECT_FLOAT_EQ(p.widthPx, 1);
  EXPECT_FLOAT_EQ(p.cx, 3);
  EXPECT_FLOAT_EQ(p.cy, 2);
}

}  // namespace
}  // namespace cuboid
