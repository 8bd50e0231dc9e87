// SPDX-License-Identifier: MIT
// Tests of `cuboid synth`: usage errors, overwrite protection, output format, and the bundled fixture.
#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/camera_json.h"
#include "io/netpbm.h"
#include "io/truth_jsonl.h"
#include "synth/scene_generator.h"
#include "test_paths.h"

namespace cuboid {
namespace {

/// Runs `cuboid ARGS` (stderr to a file); returns the exit code.
int runCuboid(const std::string& args, std::string* err = nullptr) {
  const std::string errFile = test::makeTempDir("synth-cli-err") + "/stderr";
  const std::string cmd = test::emulatorPrefix() + test::cuboidBinary() + " " + args + " >/dev/null 2>" + errFile;
  const int rc = std::system(cmd.c_str());
  if (err != nullptr) {
    std::ifstream in(errFile);
    std::stringstream ss;
    ss << in.rdbuf();
    *err = ss.str();
  }
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

ByteSpan bytesOf(const std::string& s) { return {reinterpret_cast<const unsigned char*>(s.data()), s.size()}; }

// --subpixel changes the depth noise only: the colour images and the truth stay the same.
TEST(SynthCli, SubpixelChangesOnlyTheDepthNoise) {
  const std::string base = test::makeTempDir("synth-subpixel");
  ASSERT_EQ(runCuboid("synth --scene easy --frames 1 --seed 9 --out " + base + "/a"), 0);
  ASSERT_EQ(runCuboid("synth --scene easy --frames 1 --seed 9 --subpixel 0.08 --out " + base + "/b"), 0);
  ASSERT_EQ(runCuboid("synth --scene easy --frames 1 --seed 9 --subpixel 0.2 --out " + base + "/c"), 0);
  EXPECT_EQ(readFile(base + "/a/000000.depth.pgm"), readFile(base + "/b/000000.depth.pgm"));  // the default
  EXPECT_NE(readFile(base + "/a/000000.depth.pgm"), readFile(base + "/c/000000.depth.pgm"));
  EXPECT_EQ(readFile(base + "/a/000000.color.ppm"), readFile(base + "/c/000000.color.ppm"));
  EXPECT_EQ(readFile(base + "/a/truth.jsonl"), readFile(base + "/c/truth.jsonl"));
}

// --white-plates gives every brick a plate, white for the given share: the same scene as
// the built-in magnets scene when its spec says the same (medium, 0.7).
TEST(SynthCli, WhitePlatesMakeTheMagnetsScene) {
  const std::string base = test::makeTempDir("synth-white");
  ASSERT_EQ(runCuboid("synth --scene magnets --frames 1 --seed 4 --out " + base + "/a"), 0);
  ASSERT_EQ(runCuboid("synth --scene medium --frames 1 --seed 4 --white-plates 0.7 --out " + base + "/b"), 0);
  ASSERT_EQ(runCuboid("synth --scene medium --frames 1 --seed 4 --out " + base + "/c"), 0);
  EXPECT_EQ(readFile(base + "/a/000000.color.ppm"), readFile(base + "/b/000000.color.ppm"));
  EXPECT_NE(readFile(base + "/a/000000.color.ppm"), readFile(base + "/c/000000.color.ppm"));
}

TEST(SynthCli, UsageErrorsExitTwoAndNameTheProblem) {
  const std::string dir = test::makeTempDir("synth-usage") + "/out";
  std::string err;
  EXPECT_EQ(runCuboid("synth --frames 1 --seed 1 --out " + dir, &err), 2);
  EXPECT_NE(err.find("missing --scene"), std::string::npos) << err;
  EXPECT_EQ(runCuboid("synth --scene nope --frames 1 --seed 1 --out " + dir, &err), 2);
  EXPECT_NE(err.find("unknown scene \"nope\""), std::string::npos) << err;
  EXPECT_EQ(runCuboid("synth --scene easy --frames 0 --seed 1 --out " + dir, &err), 2);
  EXPECT_NE(err.find("--frames \"0\""), std::string::npos) << err;
  EXPECT_EQ(runCuboid("synth --scene easy --frames 1 --seed 1 --subpixel 1.5 --out " + dir, &err), 2);
  EXPECT_NE(err.find("--subpixel \"1.5\""), std::string::npos) << err;
  EXPECT_EQ(runCuboid("synth --scene easy --frames 1 --seed 1 --subpixel 0.1x --out " + dir, &err), 2);
  EXPECT_NE(err.find("--subpixel \"0.1x\""), std::string::npos) << err;
  EXPECT_EQ(runCuboid("synth --scene easy --frames 1 --seed 1 --white-plates -0.5 --out " + dir, &err), 2);
  EXPECT_NE(err.find("--white-plates \"-0.5\""), std::string::npos) << err;
  EXPECT_EQ(runCuboid("synth --scene easy --frames 2 --seed -4 --out " + dir, &err), 2);
  EXPECT_NE(err.find("--seed"), std::string::npos) << err;
  EXPECT_EQ(runCuboid("synth --scene easy --frames 2 --seed 1 --out", &err), 2);
  EXPECT_NE(err.find("--out needs a value"), std::string::npos) << err;
  EXPECT_EQ(runCuboid("synth --scene easy --frames 2 --seed 1 --bogus --out " + dir, &err), 2);
  EXPECT_NE(err.find("unknown option \"--bogus\""), std::string::npos) << err;
  EXPECT_FALSE(exists(dir));
  EXPECT_EQ(runCuboid("synth --help"), 0);
}

TEST(SynthCli, WritesAParsableRecordingAndRefusesToOverwrite) {
  const std::string dir = test::makeTempDir("synth-out") + "/nested/rec";
  std::string err;
  ASSERT_EQ(runCuboid("synth --scene medium --frames 2 --seed 9 --first 5 --out " + dir, &err), 0) << err;
  // camera.json parses back to the generator's calibration.
  const std::string cam = readFile(dir + "/camera.json");
  const Result<CameraCalibration> calib = io::parseCameraJson(bytesOf(cam));
  ASSERT_TRUE(calib.isOk()) << calib.status().message();
  const CameraCalibration expected = synth::d435Calibration(synth::findScene("medium")->colorDistortion);
  EXPECT_EQ(calib->depth.width, synth::kDepthWidth);
  EXPECT_EQ(calib->color.height, synth::kColorHeight);
  EXPECT_EQ(calib->color.fx, expected.color.fx);
  EXPECT_EQ(calib->depthToColor.rotation[1], expected.depthToColor.rotation[1]);
  // Frames 5 and 6 decode at the right sizes; truth has one line each, numbered 5 and 6.
  for (const char* n : {"000005", "000006"}) {
    const std::string ppm = readFile(dir + "/" + n + ".color.ppm");
    const std::string pgm = readFile(dir + "/" + n + ".depth.pgm");
    Image<Rgb8> color(synth::kColorWidth, synth::kColorHeight);
    Image<std::uint16_t> depth(synth::kDepthWidth, synth::kDepthHeight);
    EXPECT_TRUE(io::decodePpm(bytesOf(ppm), color.view()).isOk()) << n;
    EXPECT_TRUE(io::decodePgm16(bytesOf(pgm), depth.view()).isOk()) << n;
  }
  EXPECT_FALSE(exists(dir + "/000004.color.ppm"));
  const std::string truthText = readFile(dir + "/truth.jsonl");
  const auto truth = io::parseTruthJsonl(bytesOf(truthText));
  ASSERT_TRUE(truth.isOk()) << truth.status().message();
  ASSERT_EQ(truth->size(), 2u);
  EXPECT_EQ(truth.value()[0].frame, 5u);
  EXPECT_EQ(truth.value()[1].frame, 6u);
  EXPECT_GE(truth.value()[0].bricks.size(), 4u);
  // A non-empty directory is refused (exit 1) and left as it was; --force rewrites it,
  // removing stale frames but not unrelated files.
  std::ofstream(dir + "/notes.txt") << "keep me";
  EXPECT_EQ(runCuboid("synth --scene easy --frames 1 --seed 1 --out " + dir, &err), 1);
  EXPECT_NE(err.find("not empty"), std::string::npos) << err;
  EXPECT_EQ(readFile(dir + "/truth.jsonl"), truthText);
  ASSERT_EQ(runCuboid("synth --scene easy --frames 1 --seed 1 --out " + dir + " --force", &err), 0) << err;
  EXPECT_TRUE(exists(dir + "/000000.color.ppm"));
  EXPECT_FALSE(exists(dir + "/000005.color.ppm"));
  EXPECT_TRUE(exists(dir + "/notes.txt"));
}

// fixtures/sample/README.md states the command that made the fixture; running it again
// must give byte-identical files.
TEST(SynthFixture, RegeneratingTheSampleGivesIdenticalBytes) {
  const std::string fixture = test::sourceDir() + "/fixtures/sample";
  const std::string readme = readFile(fixture + "/README.md");
  ASSERT_FALSE(readme.empty()) << "missing " << fixture << "/README.md";
  const std::size_t at = readme.find("`cuboid synth ");
  ASSERT_NE(at, std::string::npos) << "README.md does not state the command";
  const std::size_t end = readme.find('`', at + 1);
  std::string command = readme.substr(at + 8, end - at - 8);  // "synth --scene ..."
  const std::size_t outAt = command.find(" --out ");
  ASSERT_NE(outAt, std::string::npos) << command;
  command = command.substr(0, outAt);
  const std::string dir = test::makeTempDir("synth-fixture") + "/sample";
  std::string err;
  ASSERT_EQ(runCuboid(command + " --out " + dir, &err), 0) << command << ": " << err;
  std::vector<std::string> names = {"camera.json", "truth.jsonl"};
  for (int i = 0;; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.color.ppm", i);
    if (!exists(fixture + "/" + name)) break;
    names.emplace_back(name);
    std::snprintf(name, sizeof(name), "%06d.depth.pgm", i);
    names.emplace_back(name);
  }
  ASSERT_GE(names.size(), 4u);
  for (const std::string& name : names) {
    const std::string want = readFile(fixture + "/" + name);
    ASSERT_FALSE(want.empty()) << name;
    EXPECT_TRUE(readFile(dir + "/" + name) == want) << name << " differs from the fixture";
  }
}

}  // namespace
}  // namespace cuboid
