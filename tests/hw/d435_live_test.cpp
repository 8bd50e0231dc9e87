// SPDX-License-Identifier: MIT
// Live D435 checks on real hardware. NOT part of the default suite (target cuboid_hw_tests,
// no ctest registration); skips when no camera is attached. Never counts as coverage.
#include <gtest/gtest.h>

#include "drivers/d435_discovery.h"
#include "drivers/d435_source.h"

namespace cuboid {
namespace {

// Skips the test unless a complete D435 is attached.
#define CUBOID_D435_OR_SKIP()                                                        \
  D435List list_;                                                                    \
  ASSERT_TRUE(discoverD435(posixSys(), list_).isOk());                               \
  if (list_.count == 0 || !list_.cameras[0].complete())                              \
  GTEST_SKIP() << "no RealSense D435 attached (or its nodes are not accessible)"

TEST(D435Live, ReadsCalibrationThatValidates) {
  CUBOID_D435_OR_SKIP();
  D435Source src(posixSys(), D435Options{});
  Status s = src.open("auto");
  ASSERT_TRUE(s.isOk()) << s.message();
  const CameraCalibration& c = src.calibration();
  EXPECT_TRUE(validateCalibration(c).isOk());
  // Plausibility against the typical unit (D435.md 6): focal lengths within 10 %.
  EXPECT_NEAR(c.depth.fx / 418.26 * (848.0 / c.depth.width), 1.0, 0.1);
  EXPECT_NEAR(c.depthToColor.translation[0], 0.015, 0.005);
  std::printf("firmware %s, depth fx %.2f, colour fx %.2f, units %g\n", src.firmware().versionText, c.depth.fx,
              c.color.fx, c.depthScaleM);
}

TEST(D435Live, StreamsPairedFrames) {
  CUBOID_D435_OR_SKIP();
  D435Source src(posixSys(), D435Options{});
  ASSERT_TRUE(src.open("auto").isOk());
  int frames = 0;
  for (int i = 0; i < 90 && frames < 60; ++i) {
    Frame f;
    Result<SourceState> r = src.next(f);
    ASSERT_TRUE(r.isOk()) << r.status().message();
    if (r.value() != SourceState::Frame) continue;
    ++frames;
    // Some depth must be valid in any normal scene.
    int valid = 0;
    for (int x = 0; x < f.depth.width; x += 8) valid += f.depth.at(x, f.depth.height / 2) != 0;
    EXPECT_GT(valid, 0);
  }
  EXPECT_GE(frames, 55);
  std::printf("frames %llu, error-flagged %llu, short %llu, unpaired %llu, time-outs %llu\n",
              static_cast<unsigned long long>(src.stats().frames),
              static_cast<unsigned long long>(src.stats().errorFlagged),
              static_cast<unsigned long long>(src.stats().shortBuffers),
              static_cast<unsigned long long>(src.stats().unpaired),
              static_cast<unsigned long long>(src.stats().timeouts));
}

}  // namespace
}  // namespace cuboid
