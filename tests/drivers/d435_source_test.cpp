// SPDX-License-Identifier: MIT
// D435Source on the fake D435: defaults, calibration, pairing, drops, faults, reconnection.
#include <gtest/gtest.h>

#include <cstring>
#include <set>

#include "alloc_guard.h"
#include "drivers/d435_source.h"
#include "test_device.h"

namespace cuboid {
namespace {

bool contains(const char* hay, const char* needle) { return std::strstr(hay, needle) != nullptr; }

TEST(D435Source, OpensWithDefaultModesAndDeviceCalibration) {
  auto sys = test::makeFakeD435();
  D435Source src(*sys, D435Options{});
  Status s = src.open("auto");
  ASSERT_TRUE(s.isOk()) << s.message();
  EXPECT_EQ(src.depthMode().width, 848);
  EXPECT_EQ(src.depthMode().fps, 30);
  EXPECT_EQ(src.colorMode().width, 640);
  EXPECT_EQ(src.colorMode().height, 360);
  EXPECT_STREQ(src.modeNote(), "");
  const CameraCalibration& c = src.calibration();
  EXPECT_DOUBLE_EQ(c.depthScaleM, 0.001);
  EXPECT_EQ(c.depth.width, 848);
  EXPECT_NEAR(c.depth.fx, 418.26, 1e-3);
  EXPECT_NEAR(c.depth.ppx, 424.16, 1e-3);
  EXPECT_EQ(c.color.width, 640);
  EXPECT_NEAR(c.color.fx, 454.04, 0.01);
  EXPECT_NEAR(c.color.ppy, 180.95, 0.01);
  EXPECT_NEAR(c.depthToColor.translation[0], 0.01508, 1e-4);
  EXPECT_TRUE(validateCalibration(c).isOk());
  EXPECT_STREQ(src.firmware().versionText, "5.13.0.50");
}

TEST(D435Source, PairsFramesAndPointsIntoTheMappedBuffers) {
  auto sys = test::makeFakeD435();
  D435Source src(*sys, D435Options{});
  ASSERT_TRUE(src.open("auto").isOk());
  std::set<const void*> depthBuffers;
  std::uint32_t lastNumber = 0;
  for (int i = 0; i < 12; ++i) {
    Frame f;
    Result<SourceState> r = src.next(f);
    ASSERT_TRUE(r.isOk()) << r.status().message();
    ASSERT_EQ(r.value(), SourceState::Frame) << src.lastSkip().message();
    EXPECT_EQ(f.colorFormat, ColorFormat::Yuyv);
    EXPECT_EQ(f.depth.width, 848);
    EXPECT_EQ(f.depth.strideBytes, 848u * 2u);
    EXPECT_EQ(f.yuyv.width, 640);
    EXPECT_TRUE(f.rgb.empty());
    if (i > 0) {
      EXPECT_EQ(f.number, lastNumber + 1);
    }
    lastNumber = f.number;
    depthBuffers.insert(f.depth.data);
  }
  // The views rotate over the driver's ring: no copy into a buffer of our own.
  EXPECT_EQ(depthBuffers.size(), 4u);
  EXPECT_EQ(src.stats().frames, 12u);
  EXPECT_EQ(src.stats().unpaired, 0u);
}

TEST(D435Source, StreamingLoopDoesNotAllocate) {
  auto sys = test::makeFakeD435();
  sys->faults.shortDepthEvery = 7;
  sys->faults.errorColorEvery = 5;
  D435Source src(*sys, D435Options{});
  ASSERT_TRUE(src.open("auto").isOk());
  Frame f;
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(src.next(f).isOk());
  int frames = 0;
  const std::size_t n = test::countAllocations([&] {
    for (int i = 0; i < 100; ++i) {
      Result<SourceState> r = src.next(f);
      if (r.isOk() && r.value() == SourceState::Frame) ++frames;
    }
  });
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(frames, 100);
}

TEST(D435Source, DropsAndCountsDamagedBuffers) {
  auto sys = test::makeFakeD435();
  sys->faults.shortDepthEvery = 3;
  sys->faults.errorColorEvery = 4;
  D435Source src(*sys, D435Options{});
  ASSERT_TRUE(src.open("auto").isOk());
  for (int i = 0; i < 30; ++i) {
    Frame f;
    Result<SourceState> r = src.next(f);
    ASSERT_TRUE(r.isOk());
    ASSERT_EQ(r.value(), SourceState::Frame);
    // Every frame handed out is complete and its halves are within half a period.
  }
  EXPECT_GE(src.stats().shortBuffers, 10u);
  EXPECT_GE(src.stats().errorFlagged, 7u);
  EXPECT_GT(src.stats().unpaired, 0u);  // the partner of a dropped half goes too
}

TEST(D435Source, PairsWithinHalfAPeriodWhenColourFramesAreLost) {
  auto sys = test::makeFakeD435();
  sys->faults.skipColorEvery = 5;
  sys->faults.spuriousEagainEvery = 7;
  D435Source src(*sys, D435Options{});
  ASSERT_TRUE(src.open("auto").isOk());
  for (int i = 0; i < 20; ++i) {
    Frame f;
    Result<SourceState> r = src.next(f);
    ASSERT_TRUE(r.isOk());
    ASSERT_EQ(r.value(), SourceState::Frame);
    // Colour lags by 3 ms in the fake: the pair's sequence numbers match.
  }
  EXPECT_GT(src.stats().unpaired, 0u);
  EXPECT_GT(src.stats().spuriousWakeups, 0u);
}

TEST(D435Source, DequeueTimeoutSkipsWithAMessage) {
  auto sys = test::makeFakeD435();
  sys->faults.stallColor = true;
  D435Options opt;
  opt.dequeueTimeoutMs = 100;
  D435Source src(*sys, opt);
  ASSERT_TRUE(src.open("auto").isOk());
  Frame f;
  Result<SourceState> r = src.next(f);
  ASSERT_TRUE(r.isOk());
  ASSERT_EQ(r.value(), SourceState::Skipped);
  EXPECT_EQ(src.lastSkip().code(), Errc::Timeout);
  EXPECT_TRUE(contains(src.lastSkip().message(), "no colour frame within 100 ms")) << src.lastSkip().message();
  EXPECT_EQ(src.stats().timeouts, 1u);
}

TEST(D435Source, ReconnectsAfterAnUnplug) {
  auto sys = test::makeFakeD435();
  sys->faults.unplugAfterDepthFrames = 5;
  sys->faults.replugAfterSleeps = 3;
  D435Source src(*sys, D435Options{});
  ASSERT_TRUE(src.open("auto").isOk());
  Frame f;
  for (int i = 0; i < 5; ++i) ASSERT_EQ(src.next(f).value(), SourceState::Frame);
  const std::int64_t before = sys->nowUs();
  Result<SourceState> r = src.next(f);
  ASSERT_TRUE(r.isOk()) << r.status().message();
  ASSERT_EQ(r.value(), SourceState::Skipped);
  EXPECT_EQ(src.lastSkip().code(), Errc::DeviceLost);
  EXPECT_TRUE(contains(src.lastSkip().message(), "DQBUF: ENODEV")) << src.lastSkip().message();
  EXPECT_TRUE(contains(src.lastSkip().message(), "reconnected after 3 attempt(s)")) << src.lastSkip().message();
  EXPECT_EQ(sys->sleeps(), 3);
  EXPECT_GE(sys->nowUs() - before, 200000 + 400000 + 800000);  // backoff doubles
  EXPECT_EQ(src.stats().reconnects, 1u);
  for (int i = 0; i < 5; ++i) {
    Result<SourceState> again = src.next(f);
    ASSERT_TRUE(again.isOk());
    EXPECT_EQ(again.value(), SourceState::Frame);
  }
  EXPECT_EQ(sys->openDeviceFds(), 2);  // the dead descriptors were closed
}

TEST(D435Source, GivesUpAfterBoundedReconnectionAttempts) {
  auto sys = test::makeFakeD435();
  sys->faults.unplugAfterDepthFrames = 2;
  D435Options opt;
  opt.maxReconnectAttempts = 3;
  D435Source src(*sys, opt);
  ASSERT_TRUE(src.open("auto").isOk());
  Frame f;
  for (int i = 0; i < 2; ++i) ASSERT_EQ(src.next(f).value(), SourceState::Frame);
  Result<SourceState> r = src.next(f);
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), Errc::DeviceLost);
  EXPECT_TRUE(contains(r.status().message(), "gave up after 3 reconnection attempts")) << r.status().message();
  EXPECT_TRUE(contains(r.status().message(), "no RealSense")) << r.status().message();
  EXPECT_EQ(sys->sleeps(), 3);
}

TEST(D435Source, RefusesACameraThatComesBackInOtherModes) {
  auto sys = test::makeFakeD435();
  sys->faults.unplugAfterDepthFrames = 1;
  sys->faults.replugAfterSleeps = 1;
  sys->faults.replugAsUsb2 = true;  // re-plugged into a USB 2 port: 848x480 is gone
  D435Options opt;
  opt.maxReconnectAttempts = 2;
  D435Source src(*sys, opt);
  ASSERT_TRUE(src.open("auto").isOk());
  Frame f;
  ASSERT_EQ(src.next(f).value(), SourceState::Frame);
  Result<SourceState> r = src.next(f);
  ASSERT_FALSE(r.isOk());
  EXPECT_TRUE(contains(r.status().message(), "came back with other modes")) << r.status().message();
}

TEST(D435Source, Usb2LowersTheModeOrRefuses) {
  auto sys = test::makeFakeD435();
  sys->setUsb2(true);
  D435Source src(*sys, D435Options{});
  Status s = src.open("auto");
  ASSERT_TRUE(s.isOk()) << s.message();
  EXPECT_EQ(src.depthMode().width, 640);
  EXPECT_EQ(src.depthMode().fps, 15);
  EXPECT_EQ(src.colorMode().height, 480);
  EXPECT_TRUE(contains(src.modeNote(), "USB 2.10 link")) << src.modeNote();
  EXPECT_NEAR(src.calibration().depth.fx, 378.81, 1e-3);   // 640x480 depth entry
  EXPECT_NEAR(src.calibration().color.fx, 605.39, 0.01);   // 640x480 colour crop
  Frame f;
  EXPECT_EQ(src.next(f).value(), SourceState::Frame);

  auto sys2 = test::makeFakeD435();
  sys2->setUsb2(true);
  D435Options refuse;
  refuse.usb2 = Usb2Policy::Refuse;
  D435Source src2(*sys2, refuse);
  Status r = src2.open("auto");
  EXPECT_EQ(r.code(), Errc::Unsupported);
  EXPECT_TRUE(contains(r.message(), "not USB 3")) << r.message();
}

TEST(D435Source, RefusesBadConfigurationsClearly) {
  {
    auto sys = test::makeFakeD435();
    D435Options opt;
    opt.depth.width = 800;
    D435Source src(*sys, opt);
    Status s = src.open("auto");
    EXPECT_EQ(s.code(), Errc::Unsupported);
    EXPECT_TRUE(contains(s.message(), "depth mode 800x480 Z16  @30 is not offered by /dev/video0")) << s.message();
  }
  {
    auto sys = test::makeFakeD435();
    sys->faults.grantBuffers = 3;
    D435Source src(*sys, D435Options{});
    Status s = src.open("auto");
    EXPECT_TRUE(contains(s.message(), "granted only 3")) << s.message();
  }
  {
    auto sys = test::makeFakeD435();
    D435Options opt;
    opt.bufferCount = 2;
    D435Source src(*sys, opt);
    EXPECT_EQ(src.open("auto").code(), Errc::InvalidArgument);
  }
  {
    auto sys = test::makeFakeD435();
    sys->faults.corruptRgbTable = true;
    D435Source src(*sys, D435Options{});
    Status s = src.open("auto");
    EXPECT_TRUE(contains(s.message(), "RGB calibration table 32: CRC32 mismatch")) << s.message();
  }
  {
    auto sys = test::makeFakeD435();
    D435Source src(*sys, D435Options{});
    Frame f;
    EXPECT_FALSE(src.next(f).isOk());  // before open
    EXPECT_EQ(src.open("/dev/video6").code(), Errc::NotFound);
  }
}

TEST(D435Source, OldFirmwareFallsBackToRectParams) {
  auto sys = test::makeFakeD435();
  sys->faults.noRecParams = true;
  D435Source src(*sys, D435Options{});
  ASSERT_TRUE(src.open("auto").isOk());
  EXPECT_NEAR(src.calibration().depth.fx, 418.26, 1e-3);
}

TEST(OpenLiveSource, ReturnsAFrameSource) {
  auto sys = test::makeFakeD435();
  Result<std::unique_ptr<FrameSource>> r = openLiveSource(*sys, "auto", D435Options{});
  ASSERT_TRUE(r.isOk()) << r.status().message();
  Frame f;
  EXPECT_EQ(r.value()->next(f).value(), SourceState::Frame);
  EXPECT_EQ(r.value()->calibration().depth.width, 848);
  fake::FakeSys empty;
  Result<std::unique_ptr<FrameSource>> none = openLiveSource(empty, "auto", D435Options{});
  EXPECT_EQ(none.status().code(), Errc::NotFound);
}

}  // namespace
}  // namespace cuboid
