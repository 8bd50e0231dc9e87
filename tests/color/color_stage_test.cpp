// SPDX-License-Identifier: MIT
// ColorStage end to end: candidates, counters, voting, capacities, edge cases, no heap.
#include "color/color_stage.h"

#include <gtest/gtest.h>

#include <cmath>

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
