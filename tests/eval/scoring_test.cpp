// SPDX-License-Identifier: MIT
// Scoring rules of RECORDING.md: matching radius, nearest first, invisible bricks, confusions.
#include "eval/scoring.h"

#include <gtest/gtest.h>

namespace cuboid::eval {
namespace {

io::ParsedDetection det(const char* color, double x, double y, double z) {
  io::ParsedDetection d;
  d.color = color;
  d.center[0] = x;
  d.center[1] = y;
  d.center[2] = z;
  return d;
}

io::TruthBrick brick(const char* color, double x, double y, double z, bool visible = true) {
  io::TruthBrick b;
  b.color = color;
  b.center[0] = x;
  b.center[1] = y;
  b.center[2] = z;
  b.visible = visible;
  return b;
}

TEST(Scoring, CorrectDriftedAndMissed) {
  io::TruthFrame t;
  t.bricks = {brick("red", 0, 0, 2), brick("blue", 1, 0, 3), brick("green", -1, 0, 2.5)};
  io::ParsedFrame f;
  f.detections = {det("red", 0.03, 0, 2), det("blue", 1.07, 0, 3)};
  Score s;
  s.addFrame(f, &t);
  EXPECT_EQ(s.all.visible, 3u);
  EXPECT_EQ(s.all.correct, 1u);
  EXPECT_EQ(s.all.drifted, 1u);
  EXPECT_EQ(s.all.falsePositives, 0u);
  EXPECT_DOUBLE_EQ(s.all.precision(), 1.0);
  EXPECT_NEAR(s.all.recall(), 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.all.meanErrorM(), 0.05, 1e-9);
  EXPECT_EQ(s.classTally("green").visible, 1u);
  EXPECT_DOUBLE_EQ(s.classTally("green").recall(), 0.0);
}

TEST(Scoring, BeyondTenCentimetresIsFalsePositive) {
  io::TruthFrame t;
  t.bricks = {brick("red", 0, 0, 2)};
  io::ParsedFrame f;
  f.detections = {det("red", 0.11, 0, 2)};
  Score s;
  s.addFrame(f, &t);
  EXPECT_EQ(s.all.falsePositives, 1u);
  EXPECT_EQ(s.all.correct + s.all.drifted, 0u);
}

TEST(Scoring, EachBrickMatchesOnceNearestFirst) {
  io::TruthFrame t;
  t.bricks = {brick("red", 0, 0, 2)};
  io::ParsedFrame f;
  f.detections = {det("red", 0.08, 0, 2), det("red", 0.01, 0, 2)};
  Score s;
  s.addFrame(f, &t);
  EXPECT_EQ(s.all.correct, 1u);  // the nearer one
  EXPECT_EQ(s.all.drifted, 0u);
  EXPECT_EQ(s.all.falsePositives, 1u);
  ASSERT_EQ(s.all.errorsM.size(), 1u);
  EXPECT_NEAR(s.all.errorsM[0], 0.01, 1e-12);
}

TEST(Scoring, InvisibleBricksAreNeitherRequiredNorFalse) {
  io::TruthFrame t;
  t.bricks = {brick("orange", 0, 0, 2, false)};
  io::ParsedFrame f;
  f.detections = {det("orange", 0.02, 0, 2)};
  Score s;
  s.addFrame(f, &t);
  EXPECT_EQ(s.all.visible, 0u);
  EXPECT_EQ(s.all.falsePositives, 0u);
  EXPECT_EQ(s.all.ignored, 1u);
  EXPECT_DOUBLE_EQ(s.all.precision(), 1.0);
}

TEST(Scoring, WrongColourIsAConfusionAndFalse) {
  io::TruthFrame t;
  t.bricks = {brick("red", 0, 0, 2)};
  io::ParsedFrame f;
  f.detections = {det("orange", 0.0, 0, 2)};
  Score s;
  s.addFrame(f, &t);
  EXPECT_EQ(s.all.falsePositives, 1u);
  ASSERT_EQ(s.confusions.size(), 1u);
  EXPECT_EQ(s.confusions[0].truth, "red");
  EXPECT_EQ(s.confusions[0].detected, "orange");
}

TEST(Scoring, FrameWithoutTruthCountsDetectionsAsFalse) {
  io::ParsedFrame f;
  f.detections = {det("blue", 0, 0, 5)};
  Score s;
  s.addFrame(f, nullptr);
  EXPECT_EQ(s.framesWithoutTruth, 1u);
  EXPECT_EQ(s.all.falsePositives, 1u);
  EXPECT_EQ(s.perDistance[2].falsePositives, 1u);
}

TEST(Scoring, BricksOutsideTheRangeAreNotRequired) {
  io::TruthFrame t;
  t.bricks = {brick("red", 0, 0, 2), brick("blue", 0, 0, 7)};
  io::ParsedFrame f;
  f.detections = {det("blue", 0, 0, 7.02)};
  Score s;
  s.maxRangeM = 6;
  s.addFrame(f, &t);
  EXPECT_EQ(s.all.visible, 1u);
  EXPECT_EQ(s.all.falsePositives, 0u);
  EXPECT_EQ(s.all.ignored, 1u);
  EXPECT_DOUBLE_EQ(s.all.recall(), 0.0);
}

TEST(Scoring, DistanceBins) {
  const double a[3] = {0, 0, 1.99}, b[3] = {0, 0, 2.0}, c[3] = {3, 0, 5.5}, d[3] = {0, 0, 50};
  EXPECT_EQ(distanceBin(a), 0);
  EXPECT_EQ(distanceBin(b), 1);
  EXPECT_EQ(distanceBin(c), 3);
  EXPECT_EQ(distanceBin(d), kDistanceBins - 1);
}

TEST(Scoring, PercentileNearestRank) {
  EXPECT_DOUBLE_EQ(percentile({}, 50), 0.0);
  EXPECT_DOUBLE_EQ(percentile({3, 1, 2}, 50), 2.0);
  std::vector<double> v;
  for (int i = 1; i <= 100; ++i) v.push_back(i);
  EXPECT_DOUBLE_EQ(percentile(v, 95), 95.0);
  EXPECT_DOUBLE_EQ(percentile(v, 99), 99.0);
  EXPECT_DOUBLE_EQ(percentile(v, 100), 100.0);
}

}  // namespace
}  // namespace cuboid::eval
