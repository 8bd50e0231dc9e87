// SPDX-License-Identifier: MIT
// V4l2Device against the fake D435: capabilities, mode enumeration, S_FMT, buffers, DQBUF.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "drivers/v4l2_device.h"
#include "test_device.h"

namespace cuboid {
namespace {

TEST(V4l2Device, EnumeratesModesAndSkipsUnknownFormats) {
  auto sys = test::makeFakeD435();
  V4l2Device dev(*sys);
  ASSERT_TRUE(dev.open("/dev/video0").isOk());
  EXPECT_TRUE(dev.isVideoCapture());
  EXPECT_FALSE(dev.isMetaCapture());
  EXPECT_STREQ(dev.driver(), "uvcvideo");
  std::vector<V4l2Mode> modes;
  int unknown = -1;
  ASSERT_TRUE(dev.enumModes([](const V4l2Mode& m, void* c) { static_cast<std::vector<V4l2Mode>*>(c)->push_back(m); },
                            &modes, &unknown)
                  .isOk());
  EXPECT_EQ(unknown, 1);
  ASSERT_FALSE(modes.empty());
  for (const auto& m : modes) EXPECT_EQ(m.fourcc, kFourccZ16);
  Result<bool> def = dev.supportsMode({kFourccZ16, 848, 480, 30});
  ASSERT_TRUE(def.isOk());
  EXPECT_TRUE(def.value());
  EXPECT_FALSE(dev.supportsMode({kFourccZ16, 848, 480, 45}).value());
  EXPECT_FALSE(dev.supportsMode({kFourccYuyv, 848, 480, 30}).value());
}

TEST(V4l2Device, MetadataNodesAreRecognised) {
  auto sys = test::makeFakeD435();
  V4l2Device meta(*sys);
  ASSERT_TRUE(meta.open("/dev/video1").isOk());
  EXPECT_TRUE(meta.isMetaCapture());
  EXPECT_FALSE(meta.isVideoCapture());
  V4l2Device none(*sys);
  Status s = none.open("/dev/video9");
  EXPECT_EQ(s.code(), Errc::NotFound);
  EXPECT_NE(std::strstr(s.message(), "/dev/video9: open: ENOENT"), nullptr) << s.message();
}

TEST(V4l2Device, RefusesAModeTheDriverChanges) {
  auto sys = test::makeFakeD435();
  V4l2Device dev(*sys);
  ASSERT_TRUE(dev.open("/dev/video0").isOk());
  V4l2Format f;
  Status s = dev.configure({kFourccZ16, 800, 600, 30}, &f);
  EXPECT_EQ(s.code(), Errc::Unsupported);
  EXPECT_NE(std::strstr(s.message(), "S_FMT Z16  800x600 not supported (driver chose Z16  1280x720)"), nullptr)
      << s.message();
  Status y = dev.configure({kFourccYuyv, 848, 480, 30}, &f);
  EXPECT_EQ(y.code(), Errc::Unsupported);
  Status fps = dev.configure({kFourccZ16, 848, 480, 45}, &f);
  EXPECT_NE(std::strstr(fps.message(), "@45 fps not supported"), nullptr) << fps.message();
}

TEST(V4l2Device, FailsClearlyWhenFewerBuffersAreGranted) {
  auto sys = test::makeFakeD435();
  sys->faults.grantBuffers = 2;
  V4l2Device dev(*sys);
  ASSERT_TRUE(dev.open("/dev/video0").isOk());
  ASSERT_TRUE(dev.configure({kFourccZ16, 848, 480, 30}, nullptr).isOk());
  Status s = dev.requestBuffers(4);
  EXPECT_EQ(s.code(), Errc::OutOfRange);
  EXPECT_NE(std::strstr(s.message(), "REQBUFS 4: driver granted only 2 buffers"), nullptr) << s.message();
  EXPECT_EQ(dev.bufferCount(), 0u);
  EXPECT_EQ(dev.requestBuffers(17).code(), Errc::InvalidArgument);
}

TEST(V4l2Device, StreamsFramesWithTimestamps) {
  auto sys = test::makeFakeD435();
  V4l2Device dev(*sys);
  ASSERT_TRUE(dev.open("/dev/video0").isOk());
  V4l2Format f;
  ASSERT_TRUE(dev.configure({kFourccZ16, 848, 480, 30}, &f).isOk());
  EXPECT_EQ(f.sizeImage, 848u * 480u * 2u);
  ASSERT_TRUE(dev.requestBuffers(4).isOk());
  ASSERT_TRUE(dev.start().isOk());
  std::int64_t lastTs = -1;
  for (int i = 0; i < 6; ++i) {
    Result<bool> ready = dev.waitReadable(1000);
    ASSERT_TRUE(ready.isOk());
    ASSERT_TRUE(ready.value());
    V4l2Buffer b;
    Result<bool> got = dev.dequeue(b);
    ASSERT_TRUE(got.isOk());
    ASSERT_TRUE(got.value());
    EXPECT_EQ(b.bytesUsed, f.sizeImage);
    EXPECT_EQ(b.sequence, static_cast<std::uint32_t>(i));
    if (lastTs >= 0) {
      EXPECT_EQ(b.timestampUs - lastTs, 33333);
    }
    lastTs = b.timestampUs;
    // A corner pixel sees the ground at 2.0 m (1 mm units, +-1 noise).
    std::uint16_t z;
    std::memcpy(&z, b.data, 2);
    EXPECT_NEAR(z, 2000, 1);
    // Right after a dequeue nothing else is due yet: EAGAIN -> false.
    V4l2Buffer none;
    Result<bool> again = dev.dequeue(none);
    ASSERT_TRUE(again.isOk());
    EXPECT_FALSE(again.value());
    ASSERT_TRUE(dev.queue(b.index).isOk());
  }
  EXPECT_FALSE(dev.queue(0).isOk());  // already queued
  ASSERT_TRUE(dev.stop().isOk());
}

TEST(V4l2Device, PollTimesOutWhenNothingComes) {
  auto sys = test::makeFakeD435();
  sys->faults.stallColor = true;
  V4l2Device dev(*sys);
  ASSERT_TRUE(dev.open("/dev/video4").isOk());
  ASSERT_TRUE(dev.configure({kFourccYuyv, 640, 360, 30}, nullptr).isOk());
  ASSERT_TRUE(dev.requestBuffers(4).isOk());
  ASSERT_TRUE(dev.start().isOk());
  const std::int64_t before = sys->nowUs();
  Result<bool> r = dev.waitReadable(250);
  ASSERT_TRUE(r.isOk());
  EXPECT_FALSE(r.value());
  EXPECT_EQ(sys->nowUs() - before, 250000);
}

}  // namespace
}  // namespace cuboid
