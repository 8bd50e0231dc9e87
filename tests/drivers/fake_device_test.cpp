// SPDX-License-Identifier: MIT
// The fake device itself: fixture files match their generator, frames show the scene.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "drivers/d435_source.h"
#include "test_device.h"

namespace cuboid {
namespace {

std::vector<char> slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

TEST(FakeDevice, CommittedFixtureIsWhatTheGeneratorWrites) {
  const std::string dir = test::makeTempDir("fixture");
  ASSERT_TRUE(fake::writeD435Fixture(dir).isOk());
  for (const char* name : {"sysfs.txt", "hwm_10_0.bin", "hwm_15_25.bin", "hwm_15_32.bin", "hwm_7e_0.bin",
                           "hwm_30_0.bin", "hwm_2c_9.bin"}) {
    const auto want = slurp(dir + "/" + name);
    const auto have = slurp(test::deviceFixtureDir() + "/" + name);
    ASSERT_FALSE(want.empty()) << name;
    EXPECT_EQ(want, have) << name << " differs: regenerate with make_device_fixture (fixtures/devices/README.md)";
  }
}

TEST(FakeDevice, FramesShowTheBrickWhereTheCalibrationPutsIt) {
  auto sys = test::makeFakeD435();
  D435Source src(*sys, D435Options{});
  ASSERT_TRUE(src.open("auto").isOk());
  Frame f;
  Result<SourceState> r = src.next(f);
  ASSERT_TRUE(r.isOk()) << r.status().message();
  ASSERT_EQ(r.value(), SourceState::Frame);
  const CameraCalibration& c = src.calibration();
  // The brick centre (0.10, 0.05, 1.8) projects into depth and colour at the same 3-D point.
  const Eigen::Vector3f top(0.10f, 0.05f, 1.8f);
  const Eigen::Vector2f pd = projectPoint(c.depth, top);
  EXPECT_NEAR(f.depth.at(static_cast<int>(pd.x()), static_cast<int>(pd.y())), 1800, 1);
  EXPECT_NEAR(f.depth.at(5, 5), 2000, 1);
  const Eigen::Vector2f pc = projectPoint(c.color, transformPoint(c.depthToColor, top));
  const int u = static_cast<int>(pc.x()) & ~1, v = static_cast<int>(pc.y());
  const std::uint8_t* yuyv = f.yuyv.row(v) + u * 2;
  // Red: V well above 128, U below.
  EXPECT_GT(yuyv[3], 180);
  EXPECT_LT(yuyv[1], 128);
  const std::uint8_t* ground = f.yuyv.row(5) + 10;
  EXPECT_LT(ground[3], 160);
}

}  // namespace
}  // namespace cuboid
