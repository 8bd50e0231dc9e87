// SPDX-License-Identifier: MIT
// `cuboid info` and `cuboid record` against the fake device (the --fake-device test hook);
// a recording replays to exactly the frames live mode hands the detector.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "color/hsv.h"
#include "drivers/d435_source.h"
#include "drivers/replay_source.h"
#include "test_device.h"

namespace cuboid {
namespace {

struct CmdRun {
  int code;
  std::string out, err;
};

CmdRun run(const std::string& args, const std::string& env = "") {
  const std::string dir = test::makeTempDir("app");
  const std::string cmd = env + " " + test::emulatorPrefix() + test::cuboidBinary() + " " + args + " >" + dir +
                          "/out 2>" + dir + "/err";
  const int st = std::system(cmd.c_str());
  CmdRun r{WIFEXITED(st) ? WEXITSTATUS(st) : -1, "", ""};
  std::ifstream o(dir + "/out"), e(dir + "/err");
  std::stringstream so, se;
  so << o.rdbuf();
  se << e.rdbuf();
  r.out = so.str();
  r.err = se.str();
  return r;
}

std::string fakeArg() { return "--fake-device " + test::deviceFixtureDir(); }

TEST(CuboidInfo, ListsTheFakeCamera) {
  CmdRun r = run("info " + fakeArg());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("cameras: 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("USB 3.20, 5000 Mbit/s"), std::string::npos);
  EXPECT_NE(r.out.find("848x480@90/60/30/15/6"), std::string::npos);
  EXPECT_NE(r.out.find("firmware: 5.13.0.50"), std::string::npos);
  EXPECT_NE(r.out.find("\"fx\": 418.26"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("FAKE D435"), std::string::npos);  // the hook says it is a fake
}

TEST(CuboidInfo, WarnsAboutUsb2AndRejectsUnknownDevices) {
  CmdRun r = run("info " + fakeArg(), "CUBOID_FAKE_USB2=1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("NOT USB 3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("depth 640x480@15"), std::string::npos) << r.out;
  CmdRun bad = run("info --device /dev/video42 " + fakeArg());
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("\"/dev/video42\" is not a node"), std::string::npos) << bad.err;
  CmdRun usage = run("info --bogus");
  EXPECT_EQ(usage.code, 2);
}

TEST(CuboidRecord, RecordingReplaysToTheLiveFrames) {
  const std::string out = test::makeTempDir("rec") + "/flight";
  CmdRun r = run("record --device auto --frames 4 " + fakeArg() + " " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("wrote 4 frame(s)"), std::string::npos) << r.err;

  // Live: the same fake, the same options, through D435Source directly.
  auto sys = test::makeFakeD435();
  D435Source live(*sys, D435Options{});
  ASSERT_TRUE(live.open("auto").isOk());
  Result<std::unique_ptr<ReplaySource>> replay = ReplaySource::open(posixSys(), out.c_str());
  ASSERT_TRUE(replay.isOk()) << replay.status().message();
  ASSERT_EQ(replay.value()->frameCount(), 4u);
  const CameraCalibration& a = live.calibration();
  const CameraCalibration& b = replay.value()->calibration();
  EXPECT_EQ(a.depth.fx, b.depth.fx);  // camera.json round-trips exactly
  EXPECT_EQ(a.color.ppy, b.color.ppy);
  EXPECT_EQ(a.depthToColor.translation[0], b.depthToColor.translation[0]);
  EXPECT_EQ(a.depthScaleM, b.depthScaleM);

  Image<Rgb8> rgb(live.colorMode().width, live.colorMode().height);
  for (int i = 0; i < 4; ++i) {
    Frame lf, rf;
    ASSERT_EQ(live.next(lf).value(), SourceState::Frame);
    ASSERT_EQ(replay.value()->next(rf).value(), SourceState::Frame) << replay.value()->lastSkip().message();
    ASSERT_EQ(lf.depth.width, rf.depth.width);
    ASSERT_EQ(lf.depth.height, rf.depth.height);
    for (int y = 0; y < lf.depth.height; ++y)
      ASSERT_EQ(std::memcmp(lf.depth.row(y), rf.depth.row(y), static_cast<std::size_t>(lf.depth.width) * 2), 0)
          << "depth row " << y << " of frame " << i;
    // The detector converts live YUYV with the colour stage's routine: same bytes as the PPM.
    convertYuyvToRgb(lf.yuyv, rgb.view());
    for (int y = 0; y < rgb.height(); ++y)
      ASSERT_EQ(std::memcmp(rgb.row(y), rf.rgb.row(y), static_cast<std::size_t>(rgb.width()) * 3), 0)
          << "colour row " << y << " of frame " << i;
  }
}

TEST(CuboidRecord, ReportsDeviceProblemsAndUsage) {
  const std::string out = test::makeTempDir("rec") + "/x";
  CmdRun r = run("record --device auto --frames 2 --usb2 refuse " + fakeArg() + " " + out, "CUBOID_FAKE_USB2=1");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("not USB 3"), std::string::npos) << r.err;
  CmdRun mode = run("record --device auto --depth 848x480 " + fakeArg() + " " + out);
  EXPECT_EQ(mode.code, 2);
  EXPECT_NE(mode.err.find("WxH@FPS"), std::string::npos);
  CmdRun noOut = run("record --device auto " + fakeArg());
  EXPECT_EQ(noOut.code, 2);
  CmdRun unsupported = run("record --device auto --frames 1 --depth 800x600@30 " + fakeArg() + " " + out);
  EXPECT_EQ(unsupported.code, 1);
  EXPECT_NE(unsupported.err.find("not offered"), std::string::npos) << unsupported.err;
}

}  // namespace
}  // namespace cuboid
