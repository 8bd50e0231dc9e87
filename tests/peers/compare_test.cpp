// SPDX-License-Identifier: MIT
// Tests of `cuboid compare`: argument errors, and a run without the peer on a tiny recording.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "peers_run.h"
#include "scene_frames.h"
#include "test_paths.h"

namespace cuboid {
namespace {

test::CommandOutput compare(const std::string& args, const std::string& tag) {
  const std::string tmp = test::makeTempDir(tag);
  return test::runCommand(test::emulatorPrefix() + test::cuboidBinary() + " compare " + args, tmp + "/stderr.txt");
}

// One recording of two frames with a red brick, written once for the cases below.
const std::string& tinyRecording() {
  static const std::string dir = [] {
    const std::string base = test::makeTempDir("compare-rec");
    const std::string rec = base + "/red";
    test::SynthScene s;
    s.cameraHeightM = 1.5f;
    s.pitchRad = 0.9f;
    test::SynthBox red;
    red.b = s.axisB();
    red.yawRad = 0.4f;
    s.boxes.push_back(red);
    const std::string err = test::writeSceneRecording(s, Config::defaults(), rec, 2);
    EXPECT_EQ(err, "");
    return rec;
  }();
  return dir;
}

TEST(Compare, NoRecordingIsUsageError) {
  const auto r = compare("", "cmp-none");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("no RECORDING given"), std::string::npos) << r.err;
}

TEST(Compare, UnknownOptionIsUsageError) {
  const auto r = compare("--fast " + tinyRecording(), "cmp-opt");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("unknown option \"--fast\""), std::string::npos) << r.err;
}

TEST(Compare, OptionWithoutValueIsUsageError) {
  for (const char* opt : {"--peers", "--config"}) {
    const auto r = compare(tinyRecording() + " " + opt, "cmp-val");
    EXPECT_EQ(r.exitCode, 2) << opt;
    EXPECT_NE(r.err.find(std::string(opt) + " needs a value"), std::string::npos) << r.err;
  }
}

TEST(Compare, PeersAndNoPeersExcludeEachOther) {
  const auto r = compare(tinyRecording() + " --no-peers --peers /bin/true", "cmp-excl");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("exclude each other"), std::string::npos) << r.err;
}

TEST(Compare, MissingRecordingNamesIt) {
  const auto r = compare("/nonexistent/rec --no-peers", "cmp-missing");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("/nonexistent/rec: not a recording directory"), std::string::npos) << r.err;
}

TEST(Compare, PeerThatIsNotExecutableIsBadInput) {
  const std::string tmp = test::makeTempDir("cmp-peer");
  const std::string fake = tmp + "/cuboid_peers";
  std::ofstream(fake) << "not a program\n";
  const auto r = compare(tinyRecording() + " --peers " + fake, "cmp-peer2");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("not an executable file"), std::string::npos) << r.err;
}

TEST(Compare, BadConfigNamesTheFile) {
  const std::string tmp = test::makeTempDir("cmp-cfg");
  const std::string cfg = tmp + "/bad.json";
  std::ofstream(cfg) << "{\"color\": {\"minAreaPx\": \"many\"}}\n";
  const auto r = compare(tinyRecording() + " --no-peers --config " + cfg, "cmp-cfg2");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find(cfg), std::string::npos) << r.err;
}

TEST(Compare, DirectoryWithoutCameraJsonIsBadInput) {
  const std::string tmp = test::makeTempDir("cmp-empty");
  const auto r = compare(tmp + " --no-peers", "cmp-empty2");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("camera.json"), std::string::npos) << r.err;
}

// A peer that exits non-zero loses its row (the table says why); the rest still runs.
TEST(Compare, FailingPeerIsReportedNotInvented) {
  const auto r = compare(tinyRecording() + " --peers /bin/false", "cmp-false");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("peer        not run:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no speed ratio"), std::string::npos) << r.out;
}

TEST(Compare, RepeatOutOfRangeIsUsageError) {
  for (const char* bad : {"0", "21", "3x", "-1"}) {
    const auto r = compare(tinyRecording() + " --no-peers --repeat " + bad, "cmp-rep");
    EXPECT_EQ(r.exitCode, 2) << bad;
    EXPECT_NE(r.err.find("--repeat \"" + std::string(bad) + "\""), std::string::npos) << r.err;
  }
}

// Repeated frames are timed by the fastest run; what is scored is the same as without.
TEST(Compare, RepeatTimesAgainButScoresTheSame) {
  const auto once = compare(tinyRecording() + " --no-peers", "cmp-rep1");
  const auto thrice = compare(tinyRecording() + " --no-peers --repeat 3", "cmp-rep3");
  ASSERT_EQ(once.exitCode, 0) << once.err;
  ASSERT_EQ(thrice.exitCode, 0) << thrice.err;
  EXPECT_NE(thrice.out.find("the fastest of 3 runs of each frame"), std::string::npos) << thrice.out;
  // The first six columns (frames .. recall, centre error) of every approach row agree.
  for (const char* name : {"\nours ", "\ncolor-only ", "\ndepth-only "}) {
    const std::size_t a = once.out.find(name), b = thrice.out.find(name);
    ASSERT_NE(a, std::string::npos) << once.out;
    ASSERT_NE(b, std::string::npos) << thrice.out;
    char rowA[256] = {}, rowB[256] = {};
    double msA = 0, msB = 0;
    char headA[128] = {}, headB[128] = {};
    ASSERT_EQ(std::sscanf(once.out.c_str() + a, "\n%255[^\n]", rowA), 1);
    ASSERT_EQ(std::sscanf(thrice.out.c_str() + b, "\n%255[^\n]", rowB), 1);
    // Everything up to the centre error (the 7th field), then the median ms.
    int fields = 0;
    std::size_t cut = 0;
    for (std::size_t i = 0; rowA[i] != 0 && fields < 7; ++i)
      if (rowA[i] != ' ' && (i == 0 || rowA[i - 1] == ' ') && ++fields == 7) cut = i;
    while (rowA[cut] != 0 && rowA[cut] != ' ') ++cut;
    std::snprintf(headA, sizeof headA, "%.*s", static_cast<int>(cut), rowA);
    std::snprintf(headB, sizeof headB, "%.*s", static_cast<int>(cut), rowB);
    EXPECT_STREQ(headA, headB) << name;
    EXPECT_EQ(std::sscanf(rowA + cut, "%lf", &msA), 1);
    EXPECT_EQ(std::sscanf(rowB + cut, "%lf", &msB), 1);
    EXPECT_GT(msB, 0.0) << name;
  }
}

TEST(Compare, TableWithoutPeerSaysSo) {
  const auto r = compare(tinyRecording() + " --no-peers", "cmp-run");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("peer (OpenCV/PCL reference) not run: --no-peers"), std::string::npos) << r.out;
  // The ours row: 2 frames, 2 detections, none false, recall 1 (the brick is easy).
  const std::size_t at = r.out.find("\nours ");
  ASSERT_NE(at, std::string::npos) << r.out;
  unsigned frames = 0, dets = 0, fp = 0;
  double precision = 0, recall = 0;
  ASSERT_EQ(std::sscanf(r.out.c_str() + at, "\nours %u %u %u %lf %lf", &frames, &dets, &fp, &precision, &recall), 5)
      << r.out;
  EXPECT_EQ(frames, 2u);
  EXPECT_EQ(dets, 2u);
  EXPECT_EQ(fp, 0u);
  EXPECT_DOUBLE_EQ(recall, 1.0);
  EXPECT_NE(r.out.find("\ncolor-only "), std::string::npos);
  EXPECT_NE(r.out.find("\ndepth-only "), std::string::npos);
  EXPECT_NE(r.out.find("n/a"), std::string::npos);  // no ratio without the reference
}

TEST(Compare, JsonHasEveryApproachAndDistanceBins) {
  const auto r = compare(tinyRecording() + " --no-peers --json", "cmp-json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* name : {"ours", "color-only", "depth-only", "peer"})
    EXPECT_NE(r.out.find(std::string("\"name\": \"") + name + "\""), std::string::npos) << name;
  EXPECT_NE(r.out.find("\"ran\": false, \"error\": \"--no-peers\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"distance\": [{\"bin\": "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"speed_vs_peer\": null"), std::string::npos) << r.out;
}

// --range as in eval: a range the brick is not in leaves nothing visible, so recall is
// trivially 1 and the detection near it is ignored rather than scored; a bad range is usage.
TEST(Compare, RangeLimitsTheRequiredBricks) {
  const auto all = compare(tinyRecording() + " --no-peers --json", "cmp-range-all");
  ASSERT_EQ(all.exitCode, 0) << all.err;
  EXPECT_NE(all.out.find("\"visible\": 2"), std::string::npos) << all.out;
  const auto none = compare(tinyRecording() + " --no-peers --json --range 5:6", "cmp-range-far");
  ASSERT_EQ(none.exitCode, 0) << none.err;
  EXPECT_EQ(none.out.find("\"visible\": 2"), std::string::npos) << none.out;
  EXPECT_NE(none.out.find("\"visible\": 0"), std::string::npos) << none.out;
  const auto bad = compare(tinyRecording() + " --no-peers --range 6:5", "cmp-range-bad");
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_NE(bad.err.find("--range \"6:5\""), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace cuboid
