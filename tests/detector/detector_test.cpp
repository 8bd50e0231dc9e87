// SPDX-License-Identifier: MIT
// The detector end to end in-process: no allocation, determinism, degenerate input,
// real scenes without bricks, and accuracy on synthetic scenes.
#include "cuboid/detector.h"

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "alloc_guard.h"
#include "drivers/replay_source.h"
#include "eval/scoring.h"
#include "io/detection_jsonl.h"
#include "platform/sys.h"
#include "synth/scene_generator.h"
#include "test_paths.h"

namespace cuboid {
namespace {

struct Rendered {
  Image<Rgb8> color;
  Image<std::uint16_t> depth;
  io::TruthFrame truth;
};

// Frame `frame` of gen's scene.
Rendered renderFrame(synth::SceneGenerator& gen, std::uint32_t frame) {
  const CameraCalibration& calib = gen.calibration();
  Rendered r;
  r.color.allocate(calib.color.width, calib.color.height);
  r.depth.allocate(calib.depth.width, calib.depth.height);
  EXPECT_TRUE(gen.render(frame, r.color.view(), r.depth.view(), r.truth).isOk());
  return r;
}

std::vector<Rendered> render(const synth::SceneSpec& spec, std::uint64_t seed, int frames, CameraCalibration* calib) {
  synth::SceneGenerator gen(spec, seed);
  *calib = gen.calibration();
  std::vector<Rendered> out;
  for (int i = 0; i < frames; ++i) out.push_back(renderFrame(gen, static_cast<std::uint32_t>(i)));
  return out;
}

std::vector<Rendered> render(const char* scene, std::uint64_t seed, int frames, CameraCalibration* calib) {
  const synth::SceneSpec* spec = synth::findScene(scene);
  EXPECT_NE(spec, nullptr) << scene;
  return spec != nullptr ? render(*spec, seed, frames, calib) : std::vector<Rendered>{};
}

Frame frameOf(const Rendered& r, std::uint32_t number) {
  Frame f;
  f.number = number;
  f.colorFormat = ColorFormat::Rgb8;
  f.rgb = r.color.view();
  f.depth = r.depth.view();
  return f;
}

std::string line(Detector& d, const FrameResult& r) {
  static char buf[io::kMaxDetectionLine];
  const std::size_t n =
      io::formatDetectionLine(r, d.classNames(), MutableByteSpan(reinterpret_cast<unsigned char*>(buf), sizeof buf));
  // Drop the timing, which differs run to run.
  std::string s(buf, n);
  const std::size_t ms = s.find("\"ms\": ");
  const std::size_t comma = s.find(", ", ms);
  return s.substr(0, ms) + s.substr(comma + 2);
}

TEST(Detector, ProcessNeverAllocates) {
  CameraCalibration calib;
  const std::vector<Rendered> frames = render("hard", 5, 3, &calib);
  Result<std::unique_ptr<Detector>> d = Detector::create(Config::defaults(), calib);
  ASSERT_TRUE(d.isOk()) << d.status().message();
  (void)d.value()->process(frameOf(frames[0], 0));  // first touch of every buffer outside the guard
  std::size_t detections = 0;
  const std::size_t allocs = test::countAllocations([&] {
    for (int i = 0; i < 100; ++i) {
      const FrameResult r = d.value()->process(frameOf(frames[static_cast<std::size_t>(i % 3)], static_cast<std::uint32_t>(i)));
      detections += r.detections.size();
    }
  });
  EXPECT_EQ(allocs, 0u);
  EXPECT_GT(detections, 0u) << "the frames must exercise the geometry stage";
}

TEST(Detector, SameInputSameOutput) {
  CameraCalibration calib;
  const std::vector<Rendered> frames = render("medium", 9, 3, &calib);
  Result<std::unique_ptr<Detector>> a = Detector::create(Config::defaults(), calib);
  Result<std::unique_ptr<Detector>> b = Detector::create(Config::defaults(), calib);
  ASSERT_TRUE(a.isOk() && b.isOk());
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const std::string la = line(*a.value(), a.value()->process(frameOf(frames[i], static_cast<std::uint32_t>(i))));
      const std::string lb = line(*b.value(), b.value()->process(frameOf(frames[i], static_cast<std::uint32_t>(i))));
      EXPECT_EQ(la, lb);
    }
  }
}

TEST(Detector, WrongFrameSizeIsCountedNotCrashed) {
  CameraCalibration calib;
  const std::vector<Rendered> frames = render("easy", 1, 1, &calib);
  Result<std::unique_ptr<Detector>> d = Detector::create(Config::defaults(), calib);
  ASSERT_TRUE(d.isOk());
  Image<Rgb8> small(100, 50);
  Frame f = frameOf(frames[0], 0);
  f.rgb = small.view().asConst();
  FrameResult r = d.value()->process(f);
  EXPECT_EQ(r.stats.get(Counter::BadFrameSize), 1u);
  EXPECT_TRUE(r.detections.empty());
  f = frameOf(frames[0], 0);
  f.depth = ImageView<const std::uint16_t>{};
  r = d.value()->process(f);
  EXPECT_EQ(r.stats.get(Counter::BadFrameSize), 1u);
  f.colorFormat = ColorFormat::Yuyv;  // announced YUYV, none given
  f.depth = frames[0].depth.view();
  r = d.value()->process(f);
  EXPECT_EQ(r.stats.get(Counter::BadFrameSize), 1u);
}

TEST(Detector, AllZeroDepthGivesRegionsOnly) {
  CameraCalibration calib;
  std::vector<Rendered> frames = render("easy", 2, 1, &calib);
  for (int y = 0; y < frames[0].depth.height(); ++y)
    for (int x = 0; x < frames[0].depth.width(); ++x) frames[0].depth.at(x, y) = 0;
  Result<std::unique_ptr<Detector>> d = Detector::create(Config::defaults(), calib);
  ASSERT_TRUE(d.isOk());
  const FrameResult r = d.value()->process(frameOf(frames[0], 0));
  EXPECT_TRUE(r.detections.empty());
  EXPECT_GT(r.regions.size(), 0u) << "colour candidates without depth are reported as regions";
}

TEST(Detector, BadCalibrationAndConfigAreRefusedByName) {
  CameraCalibration calib;
  (void)render("easy", 2, 1, &calib);
  CameraCalibration bad = calib;
  bad.color.fx = std::nan("");
  Result<std::unique_ptr<Detector>> d = Detector::create(Config::defaults(), bad);
  ASSERT_FALSE(d.isOk());
  EXPECT_NE(std::string(d.status().message()).find("color.fx"), std::string::npos) << d.status().message();
  Config c = Config::defaults();
  c.capacities.maxDetections = 0;
  d = Detector::create(c, calib);
  ASSERT_FALSE(d.isOk());
  EXPECT_NE(std::string(d.status().message()).find("capacities.maxDetections"), std::string::npos);
}

TEST(Detector, TinyCapacitiesAreCountedNotCrashed) {
  CameraCalibration calib;
  const std::vector<Rendered> frames = render("hard", 4, 2, &calib);
  Config c = Config::defaults();
  c.capacities.maxCandidates = 1;
  c.capacities.maxDetections = 1;
  c.capacities.maxRegions = 0;
  Result<std::unique_ptr<Detector>> d = Detector::create(c, calib);
  ASSERT_TRUE(d.isOk()) << d.status().message();
  std::uint32_t dropped = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const FrameResult r = d.value()->process(frameOf(frames[i], static_cast<std::uint32_t>(i)));
    EXPECT_LE(r.detections.size(), 1u);
    EXPECT_TRUE(r.regions.empty());
    dropped += r.stats.get(Counter::DroppedRegions) + r.stats.get(Counter::DroppedOutputRegions);
  }
  EXPECT_GT(dropped, 0u);
}

TEST(Detector, RealScenesWithoutBricksGiveNoDetections) {
  CUBOID_REALDATA_DIR_OR_SKIP(root);
  std::size_t frames = 0;
  for (const char* name : {"pcl_box_on_carpet", "pcl_mosd_boxes", "pcl_tabletop_milk", "pcl_tabletop_mug", "tum_desk"}) {
    SCOPED_TRACE(name);
    Result<std::unique_ptr<ReplaySource>> src = ReplaySource::open(posixSys(), (root + "/" + name).c_str());
    ASSERT_TRUE(src.isOk()) << src.status().message();
    Result<std::unique_ptr<Detector>> d = Detector::create(Config::defaults(), src.value()->calibration());
    ASSERT_TRUE(d.isOk()) << d.status().message();
    Frame f;
    for (;;) {
      Result<SourceState> st = src.value()->next(f);
      ASSERT_TRUE(st.isOk()) << st.status().message();
      if (st.value() == SourceState::End) break;
      ASSERT_EQ(st.value(), SourceState::Frame) << src.value()->lastSkip().message();
      const FrameResult r = d.value()->process(f);
      EXPECT_EQ(r.detections.size(), 0u) << "frame " << f.number << ": " << line(*d.value(), r);
      ++frames;
    }
  }
  EXPECT_EQ(frames, 20u);
}

// Accuracy on fresh synthetic scenes (not the ones used for tuning): precision, recall and
// centre error against the generator's truth, scored by RECORDING.md's rules.
void scoreScene(const synth::SceneSpec& spec, std::uint64_t seed, int count, const Config& config, eval::Score* score) {
  CameraCalibration calib;
  const std::vector<Rendered> frames = render(spec, seed, count, &calib);
  Result<std::unique_ptr<Detector>> d = Detector::create(config, calib);
  ASSERT_TRUE(d.isOk());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const FrameResult r = d.value()->process(frameOf(frames[i], static_cast<std::uint32_t>(i)));
    const std::string text = line(*d.value(), r);
    Result<io::ParsedFrame> parsed =
        io::parseDetectionLine(ByteSpan(reinterpret_cast<const unsigned char*>(text.data()), text.size()));
    ASSERT_TRUE(parsed.isOk()) << parsed.status().message();
    score->addFrame(parsed.value(), &frames[i].truth);
  }
}

void expectAccuracy(const char* scene, std::uint64_t seed, int count, double minPrecision, double minRecall,
                    double maxMeanErrorM, double minRangeM = 0, double maxRangeM = 1e9) {
  eval::Score score;
  score.minRangeM = minRangeM;
  score.maxRangeM = maxRangeM;
  ASSERT_NE(synth::findScene(scene), nullptr) << scene;
  scoreScene(*synth::findScene(scene), seed, count, Config::defaults(), &score);
  EXPECT_GT(score.all.visible, 0u);
  EXPECT_GE(score.all.precision(), minPrecision) << scene << ": " << score.all.falsePositives << " false positives";
  EXPECT_GE(score.all.recall(), minRecall) << scene << ": " << score.all.correct + score.all.drifted << " of "
                                           << score.all.visible;
  EXPECT_LE(score.all.meanErrorM(), maxMeanErrorM) << scene;
  EXPECT_TRUE(score.confusions.empty()) << scene;
}

TEST(DetectorAccuracy, EasyScenes) { expectAccuracy("easy", 101, 6, 1.0, 0.95, 0.02); }
// The medium floor is below the 95 % target: touching bricks cut at a wrong seam and bricks
// that occlude each other still defeat the clustering (see the issue notes). It guards what
// we have: 27 of 30 since the split of touching same-colour bricks and the tighter local
// ground (22 of 30 before).
TEST(DetectorAccuracy, MediumScenes) { expectAccuracy("medium", 102, 8, 0.995, 0.86, 0.02); }
TEST(DetectorAccuracy, CloseScenes) { expectAccuracy("close", 103, 6, 1.0, 0.90, 0.02); }
// Hard and far scenes at issue 5's working range (0.3-6 m, as `cuboid eval --range 0.3:6`).
// Floors below the measured 22/23 and 13/16, above what this stop started from.
TEST(DetectorAccuracy, HardScenesInRange) { expectAccuracy("hard", 104, 8, 0.995, 0.90, 0.03, 0.3, 6.0); }
TEST(DetectorAccuracy, FarScenesInRange) { expectAccuracy("far", 105, 8, 0.995, 0.75, 0.03, 0.3, 6.0); }
// White brick-wide magnet plates cut most tops' colour in two (BRICKS.md); the detector
// rejoins the halves (geometry step 10f, detector step 2b).
TEST(DetectorAccuracy, MagnetScenes) {
  expectAccuracy("magnets", 106, 8, 0.995, 0.90, 0.02);
  // Without the join (geometry.maxPlateGapM = 0) most bricks with a white plate are lost.
  eval::Score with, without;
  Config off = Config::defaults();
  off.geometry.maxPlateGapM = 0;
  scoreScene(*synth::findScene("magnets"), 106, 8, Config::defaults(), &with);
  scoreScene(*synth::findScene("magnets"), 106, 8, off, &without);
  const std::size_t found = with.all.correct + with.all.drifted, foundOff = without.all.correct + without.all.drifted;
  std::printf("magnets: %zu of %zu found, %zu without the join\n", found, static_cast<std::size_t>(with.all.visible),
              foundOff);
  EXPECT_GE(found, foundOff + with.all.visible / 10);
}

// A warm white balance (every colour pixel's red x 1.15 and blue x 0.85, as
// `scripts/white-balance.py DIR OUT 1.15,1,0.85`) reads sand partly as orange, and a colour
// fit (geometry step 10g) then has the class in its band on every side: nothing holds it,
// and it slid orange bricks 14-29 cm along their length, away from where depth saw their
// whole length. These are the frames of `hard` seeds 301 and 55 where it did: five false
// positives before the fit was held to the depth outline along a length seen whole, one now
// (frame 9 of seed 301, whose depth outline itself lies 16 cm off).
TEST(DetectorAccuracy, AWarmWhiteBalanceDoesNotSlideOrangesAlongTheirLength) {
  const synth::SceneSpec* spec = synth::findScene("hard");
  ASSERT_NE(spec, nullptr);
  const struct {
    std::uint64_t seed;
    std::uint32_t frame;
  } views[] = {{301, 9}, {301, 12}, {301, 18}, {55, 9}, {55, 16}};
  std::uint8_t table[3][256];
  const double gains[3] = {1.15, 1.0, 0.85};
  for (int c = 0; c < 3; ++c)
    for (int v = 0; v < 256; ++v) table[c][v] = static_cast<std::uint8_t>(std::min(255, static_cast<int>(v * gains[c] + 0.5)));
  eval::Score score;
  score.minRangeM = 0.3;
  score.maxRangeM = 6.0;
  for (const auto& view : views) {
    synth::SceneGenerator gen(*spec, view.seed);
    const CameraCalibration calib = gen.calibration();
    Rendered r = renderFrame(gen, view.frame);
    for (int y = 0; y < calib.color.height; ++y) {
      Rgb8* row = r.color.view().row(y);
      for (int x = 0; x < calib.color.width; ++x) row[x] = Rgb8{table[0][row[x].r], table[1][row[x].g], table[2][row[x].b]};
    }
    Result<std::unique_ptr<Detector>> d = Detector::create(Config::defaults(), calib);
    ASSERT_TRUE(d.isOk());
    const FrameResult result = d.value()->process(frameOf(r, view.frame));
    const std::string text = line(*d.value(), result);
    Result<io::ParsedFrame> parsed =
        io::parseDetectionLine(ByteSpan(reinterpret_cast<const unsigned char*>(text.data()), text.size()));
    ASSERT_TRUE(parsed.isOk()) << parsed.status().message();
    const std::size_t before = score.all.falsePositives;
    score.addFrame(parsed.value(), &r.truth);
    std::printf("warm hard%llu frame %u: %zu false positives\n", static_cast<unsigned long long>(view.seed), view.frame,
                static_cast<std::size_t>(score.all.falsePositives - before));
  }
  EXPECT_LE(score.all.falsePositives, 1u);
  EXPECT_GE(score.all.correct + score.all.drifted, score.all.visible * 8 / 10);
}

// A green brick at 2.8 m (`hard` seed 501, frame 13) whose box takes in part of another
// green brick: that one's cluster is cut by the box's border and rejected as partial, and
// its colour in the band around the first top, with a flat green plate on the other side,
// made step 10i drop the top as the colour running on. A cluster rejected as cut now
// explains its side of that band, as a cut strip does, and the brick is found.
TEST(DetectorAccuracy, ABrickBesideOneCutByItsBoxIsNotDroppedForItsColour) {
  const synth::SceneSpec* spec = synth::findScene("hard");
  ASSERT_NE(spec, nullptr);
  synth::SceneGenerator gen(*spec, 501);
  const CameraCalibration calib = gen.calibration();
  const Rendered r = renderFrame(gen, 13);
  Result<std::unique_ptr<Detector>> d = Detector::create(Config::defaults(), calib);
  ASSERT_TRUE(d.isOk());
  const FrameResult result = d.value()->process(frameOf(r, 13));
  // The green brick whose top centre projects nearest to colour pixel (528, 104).
  const io::TruthBrick* brick = nullptr;
  float best = 1e9f;
  for (const io::TruthBrick& b : r.truth.bricks) {
    if (b.color != "green" || !b.visible) continue;
    const Eigen::Vector3f pc = transformPoint(calib.depthToColor, Eigen::Vector3f(static_cast<float>(b.center[0]),
                                                                                  static_cast<float>(b.center[1]),
                                                                                  static_cast<float>(b.center[2])));
    const Eigen::Vector2f px = projectPoint(calib.color, pc);
    const float e = (px - Eigen::Vector2f(528, 104)).norm();
    if (e < best) {
      best = e;
      brick = &b;
    }
  }
  ASSERT_NE(brick, nullptr);
  ASSERT_LT(best, 5.0f);
  bool found = false;
  for (const Detection& det : result.detections) {
    const double dx = static_cast<double>(det.centerM[0]) - brick->center[0],
                 dy = static_cast<double>(det.centerM[1]) - brick->center[1],
                 dz = static_cast<double>(det.centerM[2]) - brick->center[2];
    found = found || (det.classId == 1 && std::sqrt(dx * dx + dy * dy + dz * dz) < 0.1);
  }
  EXPECT_TRUE(found);
}

// Depth twice as noisy as the default configuration says (stereo subpixel 0.16 instead of
// 0.08), at 0.3-6 m: each frame measures the noise on its ground and tests with it, and
// confirms tops only as far as the noise allows centres good to 10 cm (6.5 m / sqrt 2).
// With the measurement off (geometry.maxNoiseGain = 1), medium scenes lose bricks to the
// noise-scaled height and size tests, and far ones report drifted centres at 5-6 m.
TEST(DetectorAccuracy, DepthNoisierThanConfigured) {
  Config off = Config::defaults();
  off.geometry.maxNoiseGain = 1;
  eval::Score score[2][2];  // [scene: medium, far][measured, off]
  const char* scenes[2] = {"medium", "far"};
  for (int k = 0; k < 2; ++k) {
    synth::SceneSpec spec = *synth::findScene(scenes[k]);
    spec.subpixel = 0.16;
    for (int m = 0; m < 2; ++m) {
      score[k][m].minRangeM = 0.3;
      score[k][m].maxRangeM = 6.0;
      scoreScene(spec, 107, 8, m == 0 ? Config::defaults() : off, &score[k][m]);
      std::printf("noisy %s, %s: precision %.3f recall %.3f of %zu\n", scenes[k], m == 0 ? "measured" : "off",
                  score[k][m].all.precision(), score[k][m].all.recall(), static_cast<std::size_t>(score[k][m].all.visible));
    }
  }
  EXPECT_GE(score[0][0].all.precision(), 0.99);
  EXPECT_GE(score[0][0].all.recall(), 0.90);
  EXPECT_GE(score[0][0].all.recall(), score[0][1].all.recall() + 0.03);
  EXPECT_GE(score[1][0].all.precision(), 0.95);
  EXPECT_GE(score[1][0].all.precision(), score[1][1].all.precision() + 0.2);
}

}  // namespace
}  // namespace cuboid
