// SPDX-License-Identifier: MIT
// End-to-end test of cuboid_peers (the OpenCV/PCL reference) on a tiny synthetic recording.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "io/detection_jsonl.h"
#include "peers_run.h"
#include "scene_frames.h"
#include "test_paths.h"

namespace cuboid {
namespace {

struct Tiny {
  std::string dir;
  test::SynthScene scene;
};

const Tiny& tiny() {
  static const Tiny t = [] {
    Tiny r;
    r.dir = test::makeTempDir("peers-rec") + "/red";
    r.scene.cameraHeightM = 1.5f;
    r.scene.pitchRad = 0.9f;
    test::SynthBox red;
    red.b = r.scene.axisB();
    red.yawRad = 0.4f;
    r.scene.boxes.push_back(red);
    EXPECT_EQ(test::writeSceneRecording(r.scene, Config::defaults(), r.dir, 2), "");
    return r;
  }();
  return t;
}

test::CommandOutput peers(const std::string& args, const std::string& tag) {
  return test::runCommand(test::emulatorPrefix() + CUBOID_PEERS_BINARY + std::string(" ") + args,
                          test::makeTempDir(tag) + "/stderr.txt");
}

TEST(Peers, PrintsParsableDetectionLinesThatFindTheBrick) {
  const auto r = peers(tiny().dir, "peers-run");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto parsed = io::parseDetectionJsonl(ByteSpan(reinterpret_cast<const unsigned char*>(r.out.data()), r.out.size()));
  ASSERT_TRUE(parsed.isOk()) << parsed.status().message();
  ASSERT_EQ(parsed.value().size(), 2u);
  const Point3f truth = tiny().scene.topCenter(0);
  for (std::size_t f = 0; f < 2; ++f) {
    const io::ParsedFrame& pf = parsed.value()[f];
    EXPECT_EQ(pf.frame, f);
    EXPECT_TRUE(std::isfinite(pf.ms) && pf.ms > 0) << pf.ms;
    ASSERT_EQ(pf.detections.size(), 1u) << r.out;
    const io::ParsedDetection& d = pf.detections[0];
    EXPECT_EQ(d.color, "red");
    const double dx = d.center[0] - static_cast<double>(truth.x), dy = d.center[1] - static_cast<double>(truth.y),
                 dz = d.center[2] - static_cast<double>(truth.z);
    EXPECT_LT(std::sqrt(dx * dx + dy * dy + dz * dz), 0.05) << r.out;
    EXPECT_NEAR(d.size[0], 0.30, 0.05);
    EXPECT_NEAR(d.size[1], 0.20, 0.05);
  }
}

TEST(Peers, ArgumentErrors) {
  EXPECT_EQ(peers("", "peers-noarg").exitCode, 2);
  EXPECT_EQ(peers(tiny().dir + " --bogus", "peers-bogus").exitCode, 2);
  const auto missing = peers("/nonexistent/rec", "peers-missing");
  EXPECT_EQ(missing.exitCode, 1);
  EXPECT_NE(missing.err.find("/nonexistent/rec"), std::string::npos) << missing.err;
}

// --repeat N times each frame N times and reports the first run's detections.
TEST(Peers, RepeatReportsTheFirstRunsDetections) {
  EXPECT_EQ(peers(tiny().dir + " --repeat 0", "peers-rep0").exitCode, 2);
  EXPECT_EQ(peers(tiny().dir + " --repeat 21", "peers-rep21").exitCode, 2);
  const auto r = peers(tiny().dir + " --cpu-time --repeat 3", "peers-rep3");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto parsed = io::parseDetectionJsonl(ByteSpan(reinterpret_cast<const unsigned char*>(r.out.data()), r.out.size()));
  ASSERT_TRUE(parsed.isOk()) << parsed.status().message();
  ASSERT_EQ(parsed.value().size(), 2u);
  for (const io::ParsedFrame& pf : parsed.value()) {
    EXPECT_TRUE(std::isfinite(pf.ms) && pf.ms > 0) << pf.ms;
    ASSERT_EQ(pf.detections.size(), 1u) << r.out;
    EXPECT_EQ(pf.detections[0].color, "red");
  }
}

TEST(Peers, CompareRunsThePeerAndGivesRatios) {
  const auto r = test::runCommand(test::emulatorPrefix() + test::cuboidBinary() + " compare " + tiny().dir +
                                      " --peers " + CUBOID_PEERS_BINARY,
                                  test::makeTempDir("peers-cmp") + "/stderr.txt");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::size_t at = r.out.find("\npeer ");
  ASSERT_NE(at, std::string::npos) << r.out;
  unsigned frames = 0, dets = 0, fp = 0;
  double precision = 0, recall = 0;
  ASSERT_EQ(std::sscanf(r.out.c_str() + at, "\npeer %u %u %u %lf %lf", &frames, &dets, &fp, &precision, &recall), 5)
      << r.out;
  EXPECT_EQ(frames, 2u);
  EXPECT_DOUBLE_EQ(recall, 1.0);
  EXPECT_EQ(r.out.find("n/a"), std::string::npos) << r.out;  // every row has a ratio
  EXPECT_NE(r.out.find("1.0x"), std::string::npos) << r.out;  // the peer against itself
}

}  // namespace
}  // namespace cuboid
