// SPDX-License-Identifier: MIT
// ColorStage end to end: candidates, counters, voting, capacities, edge cases, no heap.
#include "color/color_stage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "alloc_guard.h"
#include "color_test_util.h"

namespace cuboid {
namespace {

constexpr Rgb8 kRed{220, 30, 30};
constexpr Rgb8 kGreen{40, 180, 50};
constexpr Rgb8 kBlue{30, 60, 210};
constexpr Rgb8 kOrange{250, 130, 20};
constexpr Rgb8 kGrey{120, 118, 115};

TEST(ColorStage, FindsOneRotatedBrick) {
  Image<Rgb8> img(160, 120);
  test::fill(img, kGrey);
  test::paintRotatedRect(img, 80, 60, 60, 24, 0.5, kRed);
  ColorStage stage;
  ASSERT_TRUE(stage.configure(Config::defaults(), 160, 120).isOk());
  FrameStats stats;
  const Span<const Candidate> c = stage.process(test::rgbFrame(img), stats);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].classId, 0);  // red
  EXPECT_NEAR(c[0].rect.cx, 80, 0.6);
  EXPECT_NEAR(c[0].rect.cy, 60, 0.6);
  EXPECT_NEAR(c[0].rect.lengthPx, 60, 1.5);
  EXPECT_NEAR(c[0].rect.widthPx, 24, 1.5);
  EXPECT_NEAR(c[0].rect.angleRad, 0.5, 0.04);
  EXPECT_NEAR(c[0].momentAngleRad, 0.5, 0.02);
  EXPECT_NEAR(c[0].areaPx, 60 * 24, 40);
  EXPECT_LE(c[0].polygonVertices, 6);
  EXPECT_LE(c[0].roi[0], c[0].bbox[0] - 6);
  EXPECT_EQ(stats.get(Counter::Candidates), 1u);
  EXPECT_EQ(stats.get(Counter::ColorComponents), 1u);
  EXPECT_EQ(stage.classMap().at(80, 60), 1);
  EXPECT_EQ(stage.classMap().at(2, 2), 0);
  EXPECT_EQ(stage.componentMap().at(80, 60), c[0].componentId);
  EXPECT_EQ(stage.componentMap().at(2, 2), -1);
}

}  // namespace
}  // namespace cuboid

namespace cuboid {
namespace {

TEST(ColorStage, ProcessNeverAllocates) {
  Image<Rgb8> img(200, 150);
  test::fill(img, kGrey);
  test::paintRotatedRect(img, 60, 50, 50, 20, 0.3, kRed);
  test::paintRotatedRect(img, 140, 100, 70, 20, -0.8, kBlue);
  test::SplitMix64 rng(7);
  for (int i = 0; i < 3000; ++i) img.at(rng.below(200), rng.below(150)) = (i & 1) ? kGreen : kOrange;
  ColorStage stage;
  ASSERT_TRUE(stage.configure(Config::defaults(), 200, 150).isOk());
  const Frame f = test::rgbFrame(img);
  FrameStats stats;
  (void)stage.process(f, stats);
  const std::size_t n = test::countAllocations([&] {
    for (int i = 0; i < 100; ++i) {
      FrameStats s;
      (void)stage.process(f, s);
    }
  });
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(stage.process(f, stats).size(), 2u);
}

}  // namespace
}  // namespace cuboid

namespace cuboid {
namespace {

Span<const Candidate> runOnce(ColorStage& stage, const Image<Rgb8>& img, FrameStats& stats) {
  return stage.process(test::rgbFrame(img), stats);
}

TEST(ColorStage, AllOneColourFrame) {
  Image<Rgb8> img(64, 48);
  test::fill(img, kBlue);
  ColorStage stage;
  ASSERT_TRUE(stage.configure(Config::defaults(), 64, 48).isOk());
  FrameStats stats;
  const Span<const Candidate> c = runOnce(stage, img, stats);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].classId, 2);
  EXPECT_EQ(c[0].areaPx, 64 * 48);
  EXPECT_EQ(c[0].bbox[2], 63);
  EXPECT_EQ(c[0].roi[0], 0);
  EXPECT_EQ(c[0].roi[3], 47);
  EXPECT_FLOAT_EQ(c[0].rect.lengthPx, 64);
  EXPECT_FLOAT_EQ(c[0].rect.widthPx, 48);
  EXPECT_EQ(c[0].polygonVertices, 4);
  // A grey frame: nothing at all.
  test::fill(img, kGrey);
  FrameStats s2;
  EXPECT_EQ(runOnce(stage, img, s2).size(), 0u);
  EXPECT_EQ(s2.get(Counter::ColorComponents), 0u);
}

TEST(ColorStage, NoiseFrameIsHandledAndDeterministic) {
  Image<Rgb8> img(160, 120);
  test::SplitMix64 rng(42);
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x)
      img.at(x, y) = Rgb8{static_cast<std::uint8_t>(rng.below(256)), static_cast<std::uint8_t>(rng.below(256)),
                          static_cast<std::uint8_t>(rng.below(256))};
  ColorStage stage;
  Config cfg = Config::defaults();
  cfg.color.minAreaPx = 3;
  ASSERT_TRUE(stage.configure(cfg, 160, 120).isOk());
  FrameStats a, b;
  const Span<const Candidate> once = runOnce(stage, img, a);
  const std::vector<Candidate> first(once.begin(), once.end());
  const Span<const Candidate> second = runOnce(stage, img, b);
  EXPECT_GT(b.get(Counter::ColorComponents), 100u);
  EXPECT_GT(b.get(Counter::SmallRegions), 100u);
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(first[i].componentId, second[i].componentId);
    EXPECT_EQ(first[i].rect.cx, second[i].rect.cx);
    EXPECT_GE(first[i].areaPx, 3);
    EXPECT_LE(first[i].polygonVertices, cfg.color.maxPolygonVertices);
    if (i > 0) {
      EXPECT_GE(first[i - 1].areaPx, first[i].areaPx);
    }
  }
}

TEST(ColorStage, OneByOneImage) {
  Image<Rgb8> img(1, 1);
  img.at(0, 0) = kRed;
  Config cfg = Config::defaults();
  ColorStage stage;
  ASSERT_TRUE(stage.configure(cfg, 1, 1).isOk());
  FrameStats s;
  EXPECT_EQ(runOnce(stage, img, s).size(), 0u);  // below minAreaPx
  EXPECT_EQ(s.get(Counter::SmallRegions), 1u);
  cfg.color.minAreaPx = 1;
  ASSERT_TRUE(stage.configure(cfg, 1, 1).isOk());
  FrameStats s2;
  const Span<const Candidate> c = runOnce(stage, img, s2);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_FLOAT_EQ(c[0].rect.lengthPx, 1);
  EXPECT_FLOAT_EQ(c[0].rect.cx, 0);
  EXPECT_EQ(c[0].roi[0], 0);
  EXPECT_EQ(c[0].roi[2], 0);
  EXPECT_EQ(c[0].polygonVertices, 1);
}

TEST(ColorStage, GrassTextureIsDropped) {
  // A green comb (grass blades 2 px wide on a 2 px spine) next to a clean blue brick: the
  // comb is texture, and nothing of it is solid enough to outlast step 3e's opening.
  Image<Rgb8> img(120, 60);
  test::fill(img, kGrey);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 60; ++x)
      if (y >= 38 || (x % 5 < 2 && y >= 4 + (x * 7) % 11)) img.at(x, y) = kGreen;
  test::paintRotatedRect(img, 90, 30, 40, 14, 0.2, kBlue);
  ColorStage stage;
  ASSERT_TRUE(stage.configure(Config::defaults(), 120, 60).isOk());
  FrameStats s;
  Span<const Candidate> c = runOnce(stage, img, s);
  EXPECT_EQ(s.get(Counter::TexturedRegions), 1u);
  EXPECT_EQ(s.get(Counter::OpenedRegions), 1u);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].classId, 2);
  EXPECT_FALSE(c[0].opened);
  // On a solid strip 8 px wide, the blades are still texture, and the strip, a bar of the
  // class like a far brick's image, is what step 3e finds in it.
  for (int y = 32; y < 38; ++y)
    for (int x = 0; x < 60; ++x) img.at(x, y) = kGreen;
  FrameStats s2;
  c = runOnce(stage, img, s2);
  EXPECT_EQ(s2.get(Counter::TexturedRegions), 1u);
  ASSERT_EQ(c.size(), 2u);
  const Candidate& strip = c[0].classId == 1 ? c[0] : c[1];
  EXPECT_EQ(strip.classId, 1);
  EXPECT_TRUE(strip.opened);
  EXPECT_EQ(strip.bbox[1], 32);  // the blades' roots are gone with them
  EXPECT_EQ(strip.bbox[3], 39);
  EXPECT_EQ(strip.areaPx, 60 * 8);
}

// Two long bricks touching, shifted along each other, 2.5 m away, make one large region of
// a step's outline; on a ground speckled with their colour (sand), specks touch it and make
// spurs that the polygon keeps, and in `hard` such regions came to 17 vertices (more than
// maxPolygonVertices) and were dropped as texture. They fill 0.7-0.8 of their minimum-area
// rectangle (color.raggedMinFill): kept. A comb of grass blades fills about 0.4: texture.
// (Here the vertex limit is lowered to make the step ragged without many specks.)
TEST(ColorStage, ARaggedRegionThatFillsItsRectangleIsNotTexture) {
  Image<Rgb8> img(640, 360);
  test::fill(img, kGrey);
  test::paintRotatedRect(img, 300, 170, 400, 40, 0.45, kOrange);
  test::paintRotatedRect(img, 300 + 60 * std::cos(0.45) - 39 * std::sin(0.45), 170 + 60 * std::sin(0.45) + 39 * std::cos(0.45),
                         400, 40, 0.45, kOrange);
  std::uint32_t lcg = 12345;
  for (int y = 0; y < 360; ++y)
    for (int x = 0; x < 640; ++x) {
      lcg = lcg * 1664525u + 1013904223u;
      if ((lcg >> 24) < 10) img.at(x, y) = kOrange;  // about 4 % of the ground
    }
  Config strict = Config::defaults();
  strict.color.maxPolygonVertices = 5;
  Config dropAll = strict;
  dropAll.color.raggedMinFill = 2;  // every ragged region is texture
  int kept[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    ColorStage stage;
    ASSERT_TRUE(stage.configure(pass == 0 ? strict : dropAll, 640, 360).isOk());
    FrameStats s;
    for (const Candidate& c : runOnce(stage, img, s)) kept[pass] += c.classId == 3 && c.areaPx > 20000 ? 1 : 0;
    EXPECT_EQ(s.get(Counter::TexturedRegions), pass == 0 ? 0u : 1u);
  }
  EXPECT_EQ(kept[0], 1);
  EXPECT_EQ(kept[1], 0);
  // Grass: blades 2 px wide every 5 px rising from a 2 px root line.
  Image<Rgb8> grass(640, 360);
  test::fill(grass, kGrey);
  for (int y = 0; y < 100; ++y)
    for (int x = 20; x < 220; ++x)
      if (y >= 98 || (x % 5 < 2 && y >= 50 + (x * 7) % 31)) grass.at(x, y) = kGreen;
  ColorStage stage;
  ASSERT_TRUE(stage.configure(Config::defaults(), 640, 360).isOk());
  FrameStats s;
  EXPECT_TRUE(runOnce(stage, grass, s).empty());
  EXPECT_EQ(s.get(Counter::TexturedRegions), 1u);
}

// Two long bricks of one colour lying across each other's end, with plates across their
// tops, make one region whose outline (the two rectangles, the plate's notch)
// comes to 17-20 polygon vertices, and it fills under 0.65 of its rectangle: over 16
// vertices it was texture, and the opening (which leaves the solid blob as it was) then
// dropped it for its fill, so neither brick had a box (magnets301 f12: 17 vertices, 0.57).
// Up to 20 it is a candidate; grass is still texture
// (ARaggedRegionThatFillsItsRectangleIsNotTexture, GrassTextureIsDropped).
TEST(ColorStage, TwoCrossingBricksWithPlatesAreOneCandidateNotTexture) {
  Image<Rgb8> img(640, 360);
  test::fill(img, kGrey);
  test::paintRotatedRect(img, 330, 140, 430, 44, 0.12, kOrange);
  test::paintRotatedRect(img, 215, 215, 300, 44, -0.55, kOrange);
  // Plates across both tops, each leaving a strip of the brick's colour beside it (the side
  // face below the plate, in view), so that each notches the outline instead of cutting it.
  test::paintRotatedRect(img, 380 - 6 * std::sin(0.12), 146 - 6 * std::cos(0.12), 26, 36, 0.12, kGrey);
  test::paintRotatedRect(img, 190 + 6 * std::sin(-0.55), 229 - 6 * std::cos(-0.55), 26, 36, -0.55, kGrey);
  const auto run = [&](int maxVertices, int* vertices) {
    Config cfg = Config::defaults();
    cfg.color.maxPolygonVertices = maxVertices;
    ColorStage stage;
    EXPECT_TRUE(stage.configure(cfg, 640, 360).isOk());
    FrameStats s;
    int found = 0;
    for (const Candidate& c : runOnce(stage, img, s)) {
      if (c.classId != 3 || c.areaPx < 20000) continue;
      ++found;
      *vertices = c.polygonVertices;
    }
    return found;
  };
  int vertices = 0;
  ASSERT_EQ(run(1000, &vertices), 1);
  std::printf("[ crossing bricks ] %d polygon vertices\n", vertices);
  EXPECT_GT(vertices, 16);
  EXPECT_LE(vertices, Config::defaults().color.maxPolygonVertices);
  EXPECT_EQ(run(Config::defaults().color.maxPolygonVertices, &vertices), 1);
  EXPECT_EQ(run(16, &vertices), 0) << "the old limit drops it";
}

// Step 3e: sand under a warm white balance gives one pixel in three the orange label. An
// orange brick lying there merges with those specks into one region whose outline is
// ragged and which fills little of its rectangle: texture (step 3b). Opened, the specks
// vanish and the brick comes out alone, its rectangle within a pixel or so of the painted
// one; the specks also leave the class map around it (those 2-10 px from the brick are
// part of its region), the brick's pixels stay. (The synthetic `medium`, `hard` and `magnets` sets with red x 1.08
// and blue x 0.92 gave back 4, 3 and 4 bricks with this step.)
TEST(ColorStage, ABrickMergedWithSpecksOfItsColourIsFoundByOpening) {
  Image<Rgb8> img(320, 200);
  test::fill(img, kGrey);
  std::uint32_t lcg = 777;
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 320; ++x) {
      lcg = lcg * 1664525u + 1013904223u;
      if ((lcg >> 24) < 85) img.at(x, y) = kOrange;  // a third of the ground
    }
  const double cx = 160, cy = 100, len = 150, wid = 30, angle = 0.3;
  test::paintRotatedRect(img, cx, cy, len, wid, angle, kOrange);
  ColorStage stage;
  ASSERT_TRUE(stage.configure(Config::defaults(), 320, 200).isOk());
  FrameStats s;
  const Span<const Candidate> c = runOnce(stage, img, s);
  EXPECT_GE(s.get(Counter::TexturedRegions), 1u);
  EXPECT_EQ(s.get(Counter::OpenedRegions), s.get(Counter::TexturedRegions));
  EXPECT_EQ(s.get(Counter::UnopenedRegions), 0u);  // and the opened runs fit their table (>= 3 px)
  int bricks = 0;
  for (const Candidate& q : c) {
    if (q.classId != 3 || q.areaPx < 2000) continue;
    ++bricks;
    EXPECT_TRUE(q.opened);
    EXPECT_NEAR(q.rect.cx, cx, 1.0);
    EXPECT_NEAR(q.rect.cy, cy, 1.0);
    // Specks touching the brick's edge can fill a 3x3 square with it: a pixel a side more.
    EXPECT_NEAR(q.rect.lengthPx, len, 3.0);
    EXPECT_NEAR(q.rect.widthPx, wid, 3.0);
  }
  EXPECT_EQ(bricks, 1);
  // The class map keeps the brick and loses the specks around it.
  const double ca = std::cos(angle), sa = std::sin(angle);
  int brickPx = 0, brickKept = 0, ringPx = 0, ringSpecks = 0;
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 320; ++x) {
      const double u = std::fabs((x - cx) * ca + (y - cy) * sa), v = std::fabs(-(x - cx) * sa + (y - cy) * ca);
      const bool inBrick = u < 0.5 * len - 1 && v < 0.5 * wid - 1;
      const bool ring = (u > 0.5 * len + 2 || v > 0.5 * wid + 2) && u < 0.5 * len + 10 && v < 0.5 * wid + 10;
      const bool orange = stage.classMap().at(x, y) == 4;
      brickPx += inBrick ? 1 : 0;
      brickKept += inBrick && orange ? 1 : 0;
      ringPx += ring ? 1 : 0;
      ringSpecks += ring && orange ? 1 : 0;
    }
  EXPECT_EQ(brickKept, brickPx);
  EXPECT_LT(ringSpecks * 20, ringPx);  // from a third of the ring to under 5 %
}

TEST(ColorStage, SameClassFragmentIsVotedOut) {
  // A red brick whose centre plate is cut off by a grey ring: the plate is a second red
  // region inside the brick's rectangle. A separate red brick 4 px away (inside the first
  // one's enlarged box, outside its rectangle) must survive.
  Image<Rgb8> img(200, 100);
  test::fill(img, kGrey);
  test::paintRotatedRect(img, 60, 50, 80, 30, 0.0, kRed);
  test::paintRotatedRect(img, 60, 50, 20, 16, 0.0, kGrey);
  test::paintRotatedRect(img, 60, 50, 12, 8, 0.0, kRed);
  test::paintRotatedRect(img, 60 + 40 + 4 + 15, 50, 30, 20, 0.0, kRed);
  ColorStage stage;
  Config cfg = Config::defaults();
  cfg.color.minAreaPx = 20;
  ASSERT_TRUE(stage.configure(cfg, 200, 100).isOk());
  FrameStats s;
  Span<const Candidate> c = runOnce(stage, img, s);
  EXPECT_EQ(s.get(Counter::Candidates), 3u);
  EXPECT_EQ(s.get(Counter::VotedOut), 1u);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_GT(c[0].areaPx, 2000);
  EXPECT_NEAR(c[1].rect.cx, 119, 1);
  // With the threshold at 100 % nothing is voted out.
  cfg.color.voteMaxOverlap = 1.0f;
  ASSERT_TRUE(stage.configure(cfg, 200, 100).isOk());
  FrameStats s2;
  c = runOnce(stage, img, s2);
  EXPECT_EQ(c.size(), 3u);
  EXPECT_EQ(s2.get(Counter::VotedOut), 0u);
}

TEST(ColorStage, ARegionFillingLittleOfItsRectangleDoesNotVote) {
  // Two red bricks joined at a right angle (an L, about 0.4 of its rectangle) and a third
  // lying in the L's corner, apart from it: the L's rectangle covers the third one, which
  // was voted out and left without a box of its own.
  Image<Rgb8> img(220, 160);
  test::fill(img, kGrey);
  test::paintRotatedRect(img, 110, 25, 180, 24, 0.0, kRed);   // the L's top bar
  test::paintRotatedRect(img, 188, 85, 24, 120, 0.0, kRed);   // ... and its right bar
  test::paintRotatedRect(img, 90, 100, 70, 24, 0.0, kRed);    // the third brick, inside
  ColorStage stage;
  Config cfg = Config::defaults();
  cfg.color.minAreaPx = 20;
  ASSERT_TRUE(stage.configure(cfg, 220, 160).isOk());
  FrameStats s;
  const Span<const Candidate> c = runOnce(stage, img, s);
  EXPECT_EQ(s.get(Counter::VotedOut), 0u);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_LT(static_cast<float>(c[0].areaPx), 0.5f * c[0].rect.lengthPx * c[0].rect.widthPx);
  EXPECT_NEAR(c[1].rect.cx, 90, 1);
  EXPECT_NEAR(c[1].rect.cy, 100, 1);
}

TEST(ColorStage, OtherClassesNeverVote) {
  Image<Rgb8> img(200, 100);
  test::fill(img, kGrey);
  test::paintRotatedRect(img, 60, 50, 80, 30, 0.0, kRed);
  test::paintRotatedRect(img, 60, 50, 12, 12, 0.0, kOrange);   // another hue inside
  test::paintRotatedRect(img, 60, 76, 40, 20, 0.0, kBlue);     // touching below
  test::paintRotatedRect(img, 150, 50, 40, 20, 0.8, kGreen);   // far away
  ColorStage stage;
  Config cfg = Config::defaults();
  cfg.color.minAreaPx = 20;
  ASSERT_TRUE(stage.configure(cfg, 200, 100).isOk());
  FrameStats s;
  const Span<const Candidate> c = runOnce(stage, img, s);
  EXPECT_EQ(s.get(Counter::Candidates), 4u);
  EXPECT_EQ(s.get(Counter::VotedOut), 0u);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0].classId, 0);  // red, largest
  EXPECT_EQ(c[3].classId, 3);  // the orange plate, smallest
}

TEST(ColorStage, FrameWideRegionDoesNotEraseOtherBricks) {
  // Grass labelled green everywhere (the default green box) with a blue brick on it.
  Image<Rgb8> img(160, 120);
  test::fill(img, kGreen);
  test::paintRotatedRect(img, 80, 60, 50, 20, 0.3, kBlue);
  ColorStage stage;
  ASSERT_TRUE(stage.configure(Config::defaults(), 160, 120).isOk());
  FrameStats s;
  const Span<const Candidate> c = runOnce(stage, img, s);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[1].classId, 2);
}

// n bricks of decreasing size in a row.
Image<Rgb8> brickRow(int n) {
  Image<Rgb8> img(40 * n, 60);
  test::fill(img, kGrey);
  for (int i = 0; i < n; ++i) test::paintRotatedRect(img, 20 + 40 * i, 30, 30 - i, 12, 0.0, kRed);
  return img;
}

TEST(ColorStage, CandidateCapacityReachedExactly) {
  const Image<Rgb8> img = brickRow(5);
  Config cfg = Config::defaults();
  cfg.color.minAreaPx = 20;
  cfg.capacities.maxCandidates = 5;
  ColorStage stage;
  ASSERT_TRUE(stage.configure(cfg, img.width(), img.height()).isOk());
  FrameStats s;
  EXPECT_EQ(runOnce(stage, img, s).size(), 5u);
  EXPECT_EQ(s.get(Counter::DroppedRegions), 0u);
  cfg.capacities.maxCandidates = 4;
  ASSERT_TRUE(stage.configure(cfg, img.width(), img.height()).isOk());
  FrameStats s2;
  const Span<const Candidate> c = runOnce(stage, img, s2);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(s2.get(Counter::DroppedRegions), 1u);
  for (const Candidate& k : c) EXPECT_LT(k.bbox[0], 160);  // the smallest (right-most) went
}

TEST(ColorStage, ComponentCapacityReachedExactly) {
  const Image<Rgb8> img = brickRow(5);
  Config cfg = Config::defaults();
  cfg.color.minAreaPx = 20;
  cfg.capacities.maxComponents = 5;
  ColorStage stage;
  ASSERT_TRUE(stage.configure(cfg, img.width(), img.height()).isOk());
  FrameStats s;
  EXPECT_EQ(runOnce(stage, img, s).size(), 5u);
  EXPECT_EQ(s.get(Counter::DroppedComponents), 0u);
  cfg.capacities.maxComponents = 4;
  ASSERT_TRUE(stage.configure(cfg, img.width(), img.height()).isOk());
  FrameStats s2;
  EXPECT_EQ(runOnce(stage, img, s2).size(), 4u);
  EXPECT_EQ(s2.get(Counter::DroppedComponents), 1u);
  EXPECT_EQ(s2.get(Counter::ColorComponents), 5u);
}

TEST(ColorStage, ContourCapacityReachedExactly) {
  Image<Rgb8> img(40, 30);
  test::fill(img, kGrey);
  for (int y = 5; y < 15; ++y)
    for (int x = 5; x < 25; ++x) img.at(x, y) = kRed;  // 20 x 10: 2 (20 + 10) - 4 = 56 points
  Config cfg = Config::defaults();
  cfg.capacities.maxContourPoints = 56;
  ColorStage stage;
  ASSERT_TRUE(stage.configure(cfg, 40, 30).isOk());
  FrameStats s;
  EXPECT_EQ(runOnce(stage, img, s).size(), 1u);
  EXPECT_EQ(s.get(Counter::TruncatedContours), 0u);
  cfg.capacities.maxContourPoints = 55;
  ASSERT_TRUE(stage.configure(cfg, 40, 30).isOk());
  FrameStats s2;
  EXPECT_EQ(runOnce(stage, img, s2).size(), 0u);
  EXPECT_EQ(s2.get(Counter::TruncatedContours), 1u);
}

TEST(ColorStage, YuyvGivesTheSameResultAsItsRgb) {
  const int w = 96, h = 64;
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(w * 2 * h));
  test::SplitMix64 rng(3);
  // Blocks of saturated chroma on a neutral background, plus luma noise.
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; x += 2) {
      std::uint8_t* p = &bytes[static_cast<std::size_t>(y * w * 2 + x * 2)];
      const int block = (x / 24) + 4 * (y / 32);
      const int u = block % 3 == 0 ? 90 : (block % 3 == 1 ? 200 : 128);
      const int v = block % 2 == 0 ? 220 : 110;
      p[0] = static_cast<std::uint8_t>(80 + rng.below(60));
      p[1] = static_cast<std::uint8_t>(u);
      p[2] = static_cast<std::uint8_t>(80 + rng.below(60));
      p[3] = static_cast<std::uint8_t>(v);
    }
  }
  Frame fy;
  fy.colorFormat = ColorFormat::Yuyv;
  fy.yuyv = ImageView<const std::uint8_t>{w, h, static_cast<std::size_t>(w * 2), bytes.data()};
  Image<Rgb8> rgb(w, h);
  convertYuyvToRgb(fy.yuyv, rgb.view());
  Config cfg = Config::defaults();
  cfg.color.minAreaPx = 10;
  ColorStage a, b;
  ASSERT_TRUE(a.configure(cfg, w, h).isOk());
  ASSERT_TRUE(b.configure(cfg, w, h).isOk());
  FrameStats sa, sb;
  const Span<const Candidate> ca = a.process(fy, sa);
  const Span<const Candidate> cb = b.process(test::rgbFrame(rgb), sb);
  int labelled = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      ASSERT_EQ(a.classMap().at(x, y), b.classMap().at(x, y)) << x << "," << y;
      labelled += a.classMap().at(x, y) != 0;
    }
  }
  EXPECT_GT(labelled, 500);
  ASSERT_EQ(ca.size(), cb.size());
  for (std::size_t i = 0; i < ca.size(); ++i) EXPECT_EQ(ca[i].areaPx, cb[i].areaPx);
  // An odd-width YUYV frame is refused, not read past its rows.
  fy.yuyv.width = w - 1;
  FrameStats sc;
  EXPECT_EQ(a.process(fy, sc).size(), 0u);
}

TEST(ColorStage, WrongSizeFrameGivesNothing) {
  Image<Rgb8> img(50, 40);
  test::fill(img, kRed);
  ColorStage stage;
  ASSERT_TRUE(stage.configure(Config::defaults(), 64, 48).isOk());
  FrameStats s;
  EXPECT_EQ(runOnce(stage, img, s).size(), 0u);
  EXPECT_EQ(stage.classMap().at(10, 10), 0);
  EXPECT_EQ(stage.componentMap().at(10, 10), -1);
  Frame empty;
  EXPECT_EQ(stage.process(empty, s).size(), 0u);
  ColorStage unconfigured;
  EXPECT_EQ(unconfigured.process(test::rgbFrame(img), s).size(), 0u);
}

TEST(ColorStage, ConfigureNamesTheBadField) {
  ColorStage stage;
  Config cfg = Config::defaults();
  cfg.color.maxPolygonVertices = 2;
  Status st = stage.configure(cfg, 64, 48);
  EXPECT_EQ(st.code(), Errc::OutOfRange);
  EXPECT_NE(std::string(st.message()).find("color.maxPolygonVertices"), std::string::npos);
  cfg = Config::defaults();
  cfg.capacities.maxContourPoints = 4;
  st = stage.configure(cfg, 64, 48);
  EXPECT_NE(std::string(st.message()).find("capacities.maxContourPoints"), std::string::npos);
  EXPECT_EQ(stage.configure(Config::defaults(), 0, 48).code(), Errc::InvalidArgument);
}

}  // namespace
}  // namespace cuboid
