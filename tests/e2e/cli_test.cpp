// SPDX-License-Identifier: MIT
// The command line as a user meets it: usage errors, bad input, skipped frames, exit codes.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "run_command.h"
#include "test_paths.h"

namespace cuboid::test {
namespace {

std::string sample() { return sourceDir() + "/fixtures/sample"; }

std::size_t countLines(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// A small synthetic recording that a test may damage (4 frames, numbered 0..3).
std::string scratchRecording(const char* tag) {
  const std::string dir = makeTempDir(tag);
  const CommandResult r = runCuboid("synth --scene easy --frames 4 --seed 3 --force --out " + shellQuote(dir));
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return dir;
}

TEST(Cli, NoArgumentsIsAUsageError) {
  const CommandResult r = runCuboid("");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("usage: cuboid COMMAND"), std::string::npos) << r.err;
}

TEST(Cli, UnknownCommandAndOptionAreUsageErrors) {
  CommandResult r = runCuboid("frobnicate");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("unknown command \"frobnicate\""), std::string::npos) << r.err;
  r = runCuboid("detect --bogus");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("unknown option \"--bogus\""), std::string::npos) << r.err;
  r = runCuboid("detect --frames 9:3 " + shellQuote(sample()));
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("A is after B"), std::string::npos) << r.err;
}

TEST(Cli, HelpGoesToStdoutAndSucceeds) {
  for (const char* cmd : {"--help", "detect --help", "eval --help", "bench --help", "synth --help", "config --help"}) {
    const CommandResult r = runCuboid(cmd);
    EXPECT_EQ(r.exitCode, 0) << cmd;
    EXPECT_NE(r.out.find("usage"), std::string::npos) << cmd;
  }
}

TEST(Cli, MissingRecordingIsBadInputNamingThePath) {
  const CommandResult r = runCuboid("detect /nonexistent/recording");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("/nonexistent/recording"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(Cli, DetectPrintsOneJsonLinePerFrameAndNothingElse) {
  const CommandResult r = runCuboid("detect " + shellQuote(sample()));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::size_t frames = countLines(readFile(sample() + "/truth.jsonl"));
  ASSERT_GT(frames, 0u);
  EXPECT_EQ(countLines(r.out), frames);
  std::size_t pos = 0;
  while (pos < r.out.size()) {
    const std::size_t end = r.out.find('\n', pos);
    const std::string line = r.out.substr(pos, end - pos);
    EXPECT_EQ(line.rfind("{\"frame\": ", 0), 0u) << line;
    EXPECT_EQ(line.back(), '}') << line;
    pos = end + 1;
  }
}

TEST(Cli, FrameRangeSelectsFrames) {
  const CommandResult all = runCuboid("detect " + shellQuote(sample()));
  const CommandResult one = runCuboid("detect --frames 1:1 " + shellQuote(sample()));
  ASSERT_EQ(one.exitCode, 0) << one.err;
  ASSERT_EQ(countLines(one.out), 1u);
  EXPECT_EQ(one.out.rfind("{\"frame\": 1,", 0), 0u) << one.out;
  EXPECT_NE(withoutTimes(all.out).find(withoutTimes(one.out)), std::string::npos);
}

TEST(Cli, OneBadFrameDoesNotLoseTheRest) {
  const std::string dir = scratchRecording("badframe");
  // Truncate one colour frame and delete the depth half of another.
  {
    const std::string ppm = dir + "/000001.color.ppm";
    std::string bytes = readFile(ppm);
    std::ofstream(ppm, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  }
  ASSERT_EQ(std::system(("rm " + shellQuote(dir + "/000002.depth.pgm")).c_str()), 0);
  const CommandResult r = runCuboid("detect " + shellQuote(dir));
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(countLines(r.out), 2u);
  EXPECT_NE(r.err.find("000001.color.ppm"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("000002"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("{\"frame\": 1,"), std::string::npos);
  EXPECT_NE(r.out.find("{\"frame\": 3,"), std::string::npos);
}

TEST(Cli, BrokenCalibrationStopsTheRunNamingTheKey) {
  const std::string dir = scratchRecording("badcalib");
  std::string json = readFile(dir + "/camera.json");
  const std::size_t at = json.find("\"fx\"");
  ASSERT_NE(at, std::string::npos);
  json.replace(at, 4, "\"fX\"");
  std::ofstream(dir + "/camera.json", std::ios::binary | std::ios::trunc) << json;
  const CommandResult r = runCuboid("detect " + shellQuote(dir));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("fx"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(Cli, OverlaysArePngFilesPerFrame) {
  const std::string out = makeTempDir("overlay");
  const CommandResult r = runCuboid("detect --frames 0:0 --overlay " + shellQuote(out) + " " + shellQuote(sample()));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string png = readFile(out + "/000000.overlay.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
}

TEST(Cli, BadConfigFileNamesTheKey) {
  const std::string dir = makeTempDir("config");
  std::ofstream(dir + "/c.json") << "{\"geometry\": {\"minDepthM\": -1}}";
  const CommandResult r = runCuboid("detect --config " + shellQuote(dir + "/c.json") + " " + shellQuote(sample()));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("geometry.minDepthM"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace cuboid::test
