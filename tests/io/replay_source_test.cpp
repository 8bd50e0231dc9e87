// SPDX-License-Identifier: MIT
// ReplaySource and RecordingWriter: round trips, skipped frames, errors, no allocation, real data.
#include "drivers/replay_source.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "alloc_guard.h"
#include "drivers/recording_writer.h"
#include "fake_fs.h"
#include "io/camera_json.h"
#include "io/netpbm.h"
#include "io/truth_jsonl.h"
#include "test_paths.h"
#include "test_util.h"

namespace cuboid {
namespace {

using test::bytesOf;

CameraCalibration smallCalib() {
  CameraCalibration c;
  c.depthScaleM = 0.001;
  c.depth = {8, 6, 6.5, 6.5, 3.5, 2.5, DistortionModel::None, {0, 0, 0, 0, 0}};
  c.color = {6, 4, 5.0, 5.0, 2.5, 1.5, DistortionModel::BrownConrady, {0.1, -0.01, 0, 0, 0}};
  c.depthToColor.translation[0] = 0.015;
  return c;
}

// Frame `n` has pixels that depend on n, so a swapped or stale frame is caught.
struct TestFrame {
  Image<Rgb8> rgb;
  Image<std::uint16_t> depth;
  TestFrame(const CameraCalibration& c, std::uint32_t n) : rgb(c.color.width, c.color.height), depth(c.depth.width, c.depth.height) {
    for (int y = 0; y < rgb.height(); ++y)
      for (int x = 0; x < rgb.width(); ++x)
        rgb.at(x, y) = Rgb8{static_cast<std::uint8_t>(n * 31 + static_cast<std::uint32_t>(x)),
                            static_cast<std::uint8_t>(y * 17), static_cast<std::uint8_t>(n)};
    for (int y = 0; y < depth.height(); ++y)
      for (int x = 0; x < depth.width(); ++x)
        depth.at(x, y) = static_cast<std::uint16_t>(n * 1000 + static_cast<std::uint32_t>(y * 100 + x) + 0x8000u);
  }
};

bool sameFrame(const Frame& f, const TestFrame& t) {
  for (int y = 0; y < t.rgb.height(); ++y)
    if (std::memcmp(f.rgb.row(y), t.rgb.row(y), static_cast<std::size_t>(t.rgb.width()) * 3) != 0) return false;
  for (int y = 0; y < t.depth.height(); ++y)
    if (std::memcmp(f.depth.row(y), t.depth.row(y), static_cast<std::size_t>(t.depth.width()) * 2) != 0) return false;
  return true;
}

std::string readFileText(const std::string& path) {
  std::string text;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    char chunk[65536];
    std::size_t n;
    while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) text.append(chunk, n);
    std::fclose(f);
  }
  return text;
}

void writeFileText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

// Writes frames `numbers` with the writer into `dir` (real file system).
void writeRecording(const std::string& dir, const std::vector<std::uint32_t>& numbers, bool truth = false) {
  const CameraCalibration c = smallCalib();
  auto w = RecordingWriter::create(posixSys(), dir.c_str(), c);
  ASSERT_TRUE(w.isOk()) << w.status().message();
  for (std::uint32_t n : numbers) {
    const TestFrame t(c, n);
    ASSERT_TRUE(w.value()->writeFrame(n, t.rgb.view(), t.depth.view()).isOk());
    if (truth) {
      io::TruthFrame tf;
      tf.frame = n;
      tf.bricks.push_back({"red", {0.1 * n, 0.2, 2.5}, n % 2 == 0});
      ASSERT_TRUE(w.value()->appendTruth(tf).isOk());
    }
  }
  EXPECT_EQ(w.value()->framesWritten(), numbers.size());
  ASSERT_TRUE(w.value()->close().isOk());
}

TEST(ReplaySource, WriterThenReplayRoundTrip) {
  const std::string dir = test::makeTempDir("replay-rt") + "/rec";
  writeRecording(dir, {5, 6, 9}, true);
  auto src = ReplaySource::open(posixSys(), dir.c_str());
  ASSERT_TRUE(src.isOk()) << src.status().message();
  ReplaySource& r = *src.value();
  ASSERT_EQ(r.frameCount(), 3u);
  EXPECT_EQ(r.frameNumbers()[0], 5u);
  EXPECT_EQ(r.frameNumbers()[2], 9u);
  EXPECT_EQ(r.truthPath(), dir + "/truth.jsonl");
  EXPECT_EQ(r.calibration().color.coeffs[0], 0.1);
  EXPECT_EQ(r.calibration().color.model, DistortionModel::BrownConrady);

  // Replayed frames written again give byte-identical files.
  const std::string dir2 = test::makeTempDir("replay-rt2") + "/copy";
  auto w2 = RecordingWriter::create(posixSys(), dir2.c_str(), r.calibration());
  ASSERT_TRUE(w2.isOk()) << w2.status().message();
  Frame f;
  for (std::uint32_t n : {5u, 6u, 9u}) {
    Result<SourceState> s = r.next(f);
    ASSERT_TRUE(s.isOk());
    ASSERT_EQ(s.value(), SourceState::Frame) << r.lastSkip().message();
    EXPECT_EQ(f.number, n);
    EXPECT_EQ(f.colorFormat, ColorFormat::Rgb8);
    EXPECT_TRUE(sameFrame(f, TestFrame(r.calibration(), n))) << "frame " << n;
    ASSERT_TRUE(w2.value()->writeFrame(f.number, f.rgb, f.depth).isOk());
  }
  EXPECT_EQ(r.next(f).value(), SourceState::End);
  EXPECT_EQ(r.next(f).value(), SourceState::End);
  for (const char* name : {"camera.json", "000005.color.ppm", "000006.depth.pgm", "000009.color.ppm", "000009.depth.pgm"})
    EXPECT_EQ(readFileText(dir2 + "/" + name), readFileText(dir + "/" + name)) << name;

  const std::string truth = readFileText(r.truthPath());
  Result<std::vector<io::TruthFrame>> t = io::parseTruthJsonl(bytesOf(truth));
  ASSERT_TRUE(t.isOk()) << t.status().message();
  ASSERT_EQ(t->size(), 3u);
  EXPECT_EQ(t.value()[2].frame, 9u);
  EXPECT_FALSE(t.value()[2].bricks[0].visible);

  r.rewind();
  ASSERT_EQ(r.next(f).value(), SourceState::Frame);
  EXPECT_EQ(f.number, 5u);
}

TEST(ReplaySource, BadAndHalfMissingFramesAreSkippedAndTheRestIsRead) {
  const std::string dir = test::makeTempDir("replay-bad") + "/rec";
  writeRecording(dir, {0, 1, 2, 3, 4, 5});
  // Frame 1 loses its depth half, frame 3's colour is truncated, frame 4's depth has the
  // wrong size, frame 5's colour is a PNG.
  ASSERT_EQ(std::remove((dir + "/000001.depth.pgm").c_str()), 0);
  const std::string color3 = readFileText(dir + "/000003.color.ppm");
  writeFileText(dir + "/000003.color.ppm", color3.substr(0, color3.size() - 5));
  writeFileText(dir + "/000004.depth.pgm", "P5\n4 4\n65535\n" + std::string(32, '\0'));
  writeFileText(dir + "/000005.color.ppm", "\x89PNG\r\n\x1a\n");

  auto src = ReplaySource::open(posixSys(), dir.c_str());
  ASSERT_TRUE(src.isOk()) << src.status().message();
  ReplaySource& r = *src.value();
  EXPECT_EQ(r.frameCount(), 6u);
  EXPECT_TRUE(r.truthPath().empty());
  Frame f;
  ASSERT_EQ(r.next(f).value(), SourceState::Frame);
  EXPECT_EQ(f.number, 0u);
  ASSERT_EQ(r.next(f).value(), SourceState::Skipped);
  EXPECT_ERROR_HAS(r.lastSkip(), "/000001.depth.pgm: missing", "only its colour half");
  ASSERT_EQ(r.next(f).value(), SourceState::Frame);
  EXPECT_EQ(f.number, 2u);
  EXPECT_TRUE(sameFrame(f, TestFrame(r.calibration(), 2)));
  ASSERT_EQ(r.next(f).value(), SourceState::Skipped);
  EXPECT_ERROR_HAS(r.lastSkip(), "/000003.color.ppm: ", "raster needs 72 bytes, file has 67");
  EXPECT_EQ(r.lastSkip().code(), Errc::Truncated);
  ASSERT_EQ(r.next(f).value(), SourceState::Skipped);
  EXPECT_ERROR_HAS(r.lastSkip(), "/000004.depth.pgm: ", "size 4x4 differs from the expected 8x6");
  ASSERT_EQ(r.next(f).value(), SourceState::Skipped);
  EXPECT_ERROR_HAS(r.lastSkip(), "/000005.color.ppm: ", "magic 0x89 0x50");
  EXPECT_EQ(r.next(f).value(), SourceState::End);
}

TEST(ReplaySource, OversizedFileIsSkipped) {
  const std::string dir = test::makeTempDir("replay-big") + "/rec";
  writeRecording(dir, {0, 1});
  // A header comment longer than the slack: the file no longer fits the one buffer.
  std::string big = readFileText(dir + "/000000.depth.pgm");
  big.insert(2, "\n#" + std::string(ReplaySource::kHeaderSlackBytes + 10, 'x'));
  writeFileText(dir + "/000000.depth.pgm", big);
  auto src = ReplaySource::open(posixSys(), dir.c_str());
  ASSERT_TRUE(src.isOk()) << src.status().message();
  Frame f;
  ASSERT_EQ(src.value()->next(f).value(), SourceState::Skipped);
  EXPECT_ERROR_HAS(src.value()->lastSkip(), "/000000.depth.pgm: larger than the", "camera.json");
  ASSERT_EQ(src.value()->next(f).value(), SourceState::Frame);
  EXPECT_EQ(f.number, 1u);
}

TEST(ReplaySource, FrameRangeAndIgnoredFiles) {
  const std::string dir = test::makeTempDir("replay-range") + "/rec";
  writeRecording(dir, {10, 11, 12, 20});
  writeFileText(dir + "/000011.label.pgm", "P5\n1 1\n255\n\n");
  writeFileText(dir + "/0000011.color.ppm", "junk");
  writeFileText(dir + "/README.md", "notes");
  ReplayOptions o;
  o.firstFrame = 11;
  o.lastFrame = 19;
  auto src = ReplaySource::open(posixSys(), dir.c_str(), o);
  ASSERT_TRUE(src.isOk()) << src.status().message();
  ASSERT_EQ(src.value()->frameCount(), 2u);
  EXPECT_EQ(src.value()->frameNumbers()[0], 11u);
  EXPECT_EQ(src.value()->frameNumbers()[1], 12u);
  o.firstFrame = 13;
  o.lastFrame = 19;
  EXPECT_ERROR_HAS(ReplaySource::open(posixSys(), dir.c_str(), o).status(), "no frames in range 13..19",
                   "the recording has 000010..000020");
  o.firstFrame = 5;
  o.lastFrame = 4;
  EXPECT_ERROR_HAS(ReplaySource::open(posixSys(), dir.c_str(), o).status(), "frame range 5..4 is empty");
}

TEST(ReplaySource, OpenErrorsNameThePath) {
  const std::string base = test::makeTempDir("replay-open");
  Result<std::unique_ptr<ReplaySource>> r = ReplaySource::open(posixSys(), (base + "/nope").c_str());
  EXPECT_EQ(r.status().code(), Errc::NotFound);
  EXPECT_ERROR_HAS(r.status(), "/nope/camera.json: ENOENT");

  const std::string empty = base + "/empty";
  ASSERT_EQ(posixSys().mkdir(empty.c_str()), 0);
  writeFileText(empty + "/camera.json", io::writeCameraJson(smallCalib()));
  EXPECT_ERROR_HAS(ReplaySource::open(posixSys(), empty.c_str()).status(), "/empty: no NNNNNN.color.ppm");

  writeFileText(empty + "/camera.json", "{\"depth_scale\": 0.001,\n \"depth\": {\"width\": 8}}");
  EXPECT_ERROR_HAS(ReplaySource::open(posixSys(), empty.c_str()).status(), "/empty/camera.json: ",
                   "missing key \"depth.height\"");
  EXPECT_ERROR_HAS(ReplaySource::open(posixSys(), "").status(), "empty directory name");
}

TEST(ReplaySource, NextDoesNotAllocate) {
  const std::string dir = test::makeTempDir("replay-alloc") + "/rec";
  writeRecording(dir, {0, 1, 2, 3});
  ASSERT_EQ(std::remove((dir + "/000002.color.ppm").c_str()), 0);
  writeFileText(dir + "/000003.depth.pgm", "P5\n8 6\n255\n" + std::string(48, '\0'));
  auto src = ReplaySource::open(posixSys(), dir.c_str());
  ASSERT_TRUE(src.isOk()) << src.status().message();
  ReplaySource& r = *src.value();
  int frames = 0, skipped = 0;
  const std::size_t allocations = test::countAllocations([&] {
    for (int pass = 0; pass < 3; ++pass) {
      r.rewind();
      Frame f;
      for (;;) {
        Result<SourceState> s = r.next(f);
        if (!s.isOk() || s.value() == SourceState::End) break;
        (s.value() == SourceState::Frame ? frames : skipped)++;
      }
    }
  });
  EXPECT_EQ(frames, 6);
  EXPECT_EQ(skipped, 6);
  EXPECT_EQ(allocations, 0u);
}

TEST(ReplaySource, ThroughAFakeFileSystem) {
  test::FakeFs fs;
  fs.shortReads = true;
  const CameraCalibration c = smallCalib();
  {
    auto w = RecordingWriter::create(fs, "rec", c);
    ASSERT_TRUE(w.isOk()) << w.status().message();
    for (std::uint32_t n : {3u, 1u}) {
      const TestFrame t(c, n);
      const Status s = w.value()->writeFrame(n, t.rgb.view(), t.depth.view());
      if (n == 1) {
        EXPECT_ERROR_HAS(s, "frame 000001 does not follow frame 000003");
      } else {
        ASSERT_TRUE(s.isOk()) << s.message();
      }
    }
    const TestFrame t(c, 7);
    ASSERT_TRUE(w.value()->writeFrame(7, t.rgb.view(), t.depth.view()).isOk());
    const TestFrame u(c, 8);
    ASSERT_TRUE(w.value()->writeFrame(8, u.rgb.view(), u.depth.view()).isOk());
  }
  ASSERT_EQ(fs.files.count("rec/camera.json"), 1u);
  fs.readError["rec/000007.depth.pgm"] = -EIO;
  auto src = ReplaySource::open(fs, "rec");
  ASSERT_TRUE(src.isOk()) << src.status().message();
  ReplaySource& r = *src.value();
  // The fake lists names in reverse: the source must still replay in frame order.
  ASSERT_EQ(r.frameCount(), 3u);
  Frame f;
  ASSERT_EQ(r.next(f).value(), SourceState::Frame);
  EXPECT_EQ(f.number, 3u);
  EXPECT_TRUE(sameFrame(f, TestFrame(c, 3)));
  ASSERT_EQ(r.next(f).value(), SourceState::Skipped);
  EXPECT_ERROR_HAS(r.lastSkip(), "rec/000007.depth.pgm: EIO");
  ASSERT_EQ(r.next(f).value(), SourceState::Frame);
  EXPECT_EQ(f.number, 8u);
  EXPECT_EQ(r.next(f).value(), SourceState::End);
}

TEST(RecordingWriter, RejectsBadCalls) {
  test::FakeFs fs;
  CameraCalibration bad = smallCalib();
  bad.color.fx = -1;
  EXPECT_ERROR_HAS(RecordingWriter::create(fs, "rec", bad).status(), "rec: calibration: color.fx");

  const CameraCalibration c = smallCalib();
  auto w = RecordingWriter::create(fs, "rec", c);
  ASSERT_TRUE(w.isOk()) << w.status().message();
  const TestFrame t(c, 0);
  EXPECT_ERROR_HAS(w.value()->writeFrame(1000000, t.rgb.view(), t.depth.view()), "1000000 has more than six digits");
  Image<Rgb8> wrong(7, 4);
  EXPECT_ERROR_HAS(w.value()->writeFrame(0, wrong.view().asConst(), t.depth.view()),
                   "colour image 7x4 differs from camera.json color 6x4");
  Image<std::uint16_t> wrongDepth(8, 5);
  EXPECT_ERROR_HAS(w.value()->writeFrame(0, t.rgb.view(), wrongDepth.view().asConst()),
                   "depth image 8x5 differs from camera.json depth 8x6");
  EXPECT_ERROR_HAS(w.value()->writeFrame(0, ImageView<const Rgb8>{}, t.depth.view()), "empty colour image");
  ASSERT_TRUE(w.value()->writeFrame(0, t.rgb.view(), t.depth.view()).isOk());
  io::TruthFrame tf;
  tf.frame = 4;
  ASSERT_TRUE(w.value()->appendTruth(tf).isOk());
  EXPECT_ERROR_HAS(w.value()->appendTruth(tf), "truth.jsonl: frame 4 does not follow frame 4");
  ASSERT_TRUE(w.value()->close().isOk());
  ASSERT_TRUE(w.value()->close().isOk());
  EXPECT_EQ(std::string(fs.files["rec/truth.jsonl"].begin(), fs.files["rec/truth.jsonl"].end()),
            "{\"frame\": 4, \"bricks\": []}\n");

  // A second recording into the same directory would interleave: refused.
  EXPECT_ERROR_HAS(RecordingWriter::create(fs, "rec", c).status(), "rec: already holds a recording (0000");
  // A missing parent directory is an I/O error naming the path.
  const std::string base = test::makeTempDir("writer-bad");
  EXPECT_ERROR_HAS(RecordingWriter::create(posixSys(), (base + "/no/such").c_str(), c).status(), "/no/such: mkdir: ENOENT");
}

TEST(RecordingWriter, WriteFrameDoesNotAllocate) {
  const std::string dir = test::makeTempDir("writer-alloc") + "/rec";
  const CameraCalibration c = smallCalib();
  auto w = RecordingWriter::create(posixSys(), dir.c_str(), c);
  ASSERT_TRUE(w.isOk()) << w.status().message();
  const TestFrame t(c, 3);
  bool ok = true;
  const std::size_t allocations = test::countAllocations([&] {
    for (std::uint32_t n = 0; n < 20; ++n) ok = ok && w.value()->writeFrame(n * 2, t.rgb.view(), t.depth.view()).isOk();
    // The error path does not allocate either.
    ok = ok && !w.value()->writeFrame(1, t.rgb.view(), t.depth.view()).isOk();
  });
  EXPECT_TRUE(ok);
  EXPECT_EQ(allocations, 0u);
  auto src = ReplaySource::open(posixSys(), dir.c_str());
  ASSERT_TRUE(src.isOk()) << src.status().message();
  EXPECT_EQ(src.value()->frameCount(), 20u);
  EXPECT_EQ(src.value()->frameNumbers()[19], 38u);
}

TEST(FrameFileName, ExactlySixDigitsAndASuffix) {
  std::uint32_t n = 0;
  detail::FrameHalf h{};
  EXPECT_TRUE(detail::parseFrameFileName("000123.color.ppm", &n, &h));
  EXPECT_EQ(n, 123u);
  EXPECT_EQ(h, detail::FrameHalf::Color);
  EXPECT_TRUE(detail::parseFrameFileName("999999.depth.pgm", &n, &h));
  EXPECT_EQ(h, detail::FrameHalf::Depth);
  for (const char* bad : {"00012.color.ppm", "0000123.color.ppm", "000123.color.pgm", "000123.label.pgm",
                          "00a123.depth.pgm", "000123.depth.pgm~", "", "camera.json"})
    EXPECT_FALSE(detail::parseFrameFileName(bad, &n, &h)) << bad;
}

// Every real recording (../shared/realdata) opens and every frame decodes.
TEST(RealData, AllRecordingsReplay) {
  CUBOID_REALDATA_DIR_OR_SKIP(root);
  const struct {
    const char* name;
    std::size_t frames;
  } expected[] = {{"pcl_box_on_carpet", 3}, {"pcl_mosd_boxes", 14}, {"pcl_tabletop_milk", 1},
                  {"pcl_tabletop_mug", 1}, {"tum_desk", 1}};
  for (const auto& e : expected) {
    SCOPED_TRACE(e.name);
    const std::string dir = root + "/" + e.name;
    auto src = ReplaySource::open(posixSys(), dir.c_str());
    ASSERT_TRUE(src.isOk()) << src.status().message();
    ReplaySource& r = *src.value();
    EXPECT_EQ(r.frameCount(), e.frames);
    EXPECT_EQ(r.calibration().depth.width, 640);
    EXPECT_EQ(r.calibration().depth.height, 480);
    EXPECT_EQ(r.calibration().depthScaleM, 0.001);
    Frame f;
    std::size_t frames = 0, withDepth = 0;
    for (;;) {
      Result<SourceState> s = r.next(f);
      ASSERT_TRUE(s.isOk());
      if (s.value() == SourceState::End) break;
      ASSERT_EQ(s.value(), SourceState::Frame) << r.lastSkip().message();
      ++frames;
      for (int y = 0; y < f.depth.height; ++y)
        for (int x = 0; x < f.depth.width; ++x) withDepth += f.depth.at(x, y) != 0;
    }
    EXPECT_EQ(frames, e.frames);
    // The README gives 52-88 % valid depth; at least half of all pixels have depth.
    EXPECT_GT(withDepth, frames * 640 * 480 / 2);
    // camera.json: write -> parse -> write is byte-identical.
    const std::string json = readFileText(dir + "/camera.json");
    Result<CameraCalibration> c = io::parseCameraJson(bytesOf(json));
    ASSERT_TRUE(c.isOk()) << c.status().message();
    const std::string w1 = io::writeCameraJson(c.value());
    EXPECT_EQ(io::writeCameraJson(io::parseCameraJson(bytesOf(w1)).value()), w1);
  }
}

// Every real Netpbm file re-encodes to exactly its original bytes (our writer and the
// conversion agree on the minimal header): decode -> encode is byte-identical.
TEST(RealData, NetpbmFilesReencodeByteIdentical) {
  CUBOID_REALDATA_DIR_OR_SKIP(root);
  std::size_t files = 0;
  for (const char* name : {"pcl_box_on_carpet", "pcl_mosd_boxes", "pcl_tabletop_milk", "pcl_tabletop_mug", "tum_desk"}) {
    const std::string dir = root + "/" + name;
    auto src = ReplaySource::open(posixSys(), dir.c_str());
    ASSERT_TRUE(src.isOk()) << src.status().message();
    Frame f;
    std::vector<unsigned char> out(io::ppmEncodedSize(640, 480));
    while (src.value()->next(f).value() == SourceState::Frame) {
      char stem[16];
      std::snprintf(stem, sizeof stem, "/%06u", f.number);
      const std::string color = readFileText(dir + stem + ".color.ppm");
      const std::string depth = readFileText(dir + stem + ".depth.pgm");
      ASSERT_EQ(io::encodePpm(f.rgb, MutableByteSpan(out.data(), out.size())), color.size()) << dir << stem;
      EXPECT_EQ(std::memcmp(out.data(), color.data(), color.size()), 0) << dir << stem;
      ASSERT_EQ(io::encodePgm16(f.depth, MutableByteSpan(out.data(), out.size())), depth.size()) << dir << stem;
      EXPECT_EQ(std::memcmp(out.data(), depth.data(), depth.size()), 0) << dir << stem;
      files += 2;
    }
  }
  EXPECT_EQ(files, 40u);
}

}  // namespace
}  // namespace cuboid
