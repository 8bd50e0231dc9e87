// SPDX-License-Identifier: MIT
// Config defaults and range checks.
#include "cuboid/config.h"

#include <gtest/gtest.h>

#include <string>

namespace cuboid {
namespace {

bool mentions(const Status& s, const char* text) { return std::string(s.message()).find(text) != std::string::npos; }

TEST(Config, DefaultsAreTheFourMbzircClasses) {
  const Config c = Config::defaults();
  ASSERT_TRUE(c.validate().isOk()) << c.validate().message();
  ASSERT_EQ(c.classes.size(), 4u);
  EXPECT_EQ(c.classIndex("red"), 0);
  EXPECT_EQ(c.classIndex("orange"), 3);
  EXPECT_EQ(c.classIndex("purple"), -1);
  EXPECT_FLOAT_EQ(c.classes[c.classIndex("blue")].lengthM, 1.20f);
  // Red wraps around hue 180.
  EXPECT_GT(c.classes[0].hsv[0].hMin, c.classes[0].hsv[0].hMax);
}

TEST(Config, OutOfRangeValueNamesTheKey) {
  Config c = Config::defaults();
  c.color.voteMaxOverlap = 1.5f;
  EXPECT_TRUE(mentions(c.validate(), "color.voteMaxOverlap"));
  c = Config::defaults();
  c.capacities.maxCandidates = 0;
  EXPECT_TRUE(mentions(c.validate(), "capacities.maxCandidates"));
  c = Config::defaults();
  c.geometry.maxCentreShiftM = -0.01f;
  EXPECT_TRUE(mentions(c.validate(), "geometry.maxCentreShiftM"));
}

TEST(Config, DuplicateAndEmptyClassesRejected) {
  Config c = Config::defaults();
  c.classes[1].name = "red";
  EXPECT_TRUE(mentions(c.validate(), "used twice"));
  c.classes.clear();
  EXPECT_FALSE(c.validate().isOk());
}

TEST(Config, BadHsvBoxRejected) {
  Config c = Config::defaults();
  c.classes[2].hsv[0].sMin = 200;
  c.classes[2].hsv[0].sMax = 100;
  EXPECT_TRUE(mentions(c.validate(), "classes[2] (blue).hsv[0]"));
}

}  // namespace
}  // namespace cuboid
