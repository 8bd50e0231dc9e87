// SPDX-License-Identifier: MIT
// Tests of SceneGenerator: determinism, truth against its own images, stacking, depth noise and bands.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "cuboid/camera.h"
#include "cuboid/config.h"
#include "synth/scene_generator.h"

namespace cuboid::synth {
namespace {

struct Frame {
  Image<Rgb8> color{kColorWidth, kColorHeight};
  Image<std::uint16_t> depth{kDepthWidth, kDepthHeight};
  io::TruthFrame truth;
  SceneInfo info;
};

void renderOrDie(SceneGenerator& gen, std::uint32_t index, Frame& f) {
  const Status st = gen.render(index, f.color.view(), f.depth.view(), f.truth, &f.info);
  ASSERT_TRUE(st.isOk()) << st.message();
}

bool sameImages(const Frame& a, const Frame& b) {
  for (int y = 0; y < kColorHeight; ++y)
    if (std::memcmp(a.color.row(y), b.color.row(y), sizeof(Rgb8) * kColorWidth) != 0) return false;
  for (int y = 0; y < kDepthHeight; ++y)
    if (std::memcmp(a.depth.row(y), b.depth.row(y), sizeof(std::uint16_t) * kDepthWidth) != 0) return false;
  return true;
}

/// Double-precision HSV on OpenCV's 8-bit scale (H 0..180, S, V 0..255): the reference.
void hsvReference(Rgb8 p, double* h, double* s, double* v) {
  const double r = p.r, g = p.g, b = p.b;
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b});
  *v = mx;
  *s = mx > 0 ? (mx - mn) / mx * 255.0 : 0.0;
  double hd = 0;
  if (mx > mn) {
    if (mx == r) hd = 60.0 * (g - b) / (mx - mn);
    else if (mx == g) hd = 120.0 + 60.0 * (b - r) / (mx - mn);
    else hd = 240.0 + 60.0 * (r - g) / (mx - mn);
  }
  if (hd < 0) hd += 360.0;
  *h = hd / 2.0;
}

/// In one of the class's HSV boxes, with S and V minima lowered to allow the darker,
/// greyer magnet plate and side light.
bool inClassColor(const BrickClass& cls, Rgb8 p) {
  double h, s, v;
  hsvReference(p, &h, &s, &v);
  for (const HsvBox& box : cls.hsv) {
    const bool hueOk = box.hMin <= box.hMax ? (h >= box.hMin && h <= box.hMax) : (h >= box.hMin || h <= box.hMax);
    if (hueOk && s >= box.sMin - 20 && s <= box.sMax && v >= box.vMin - 25 && v <= box.vMax) return true;
  }
  return false;
}

Eigen::Vector3f toColor(const CameraCalibration& c, const double p[3]) {
  return transformPoint(c.depthToColor, Eigen::Vector3f(static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])));
}

TEST(SceneGenerator, SameSeedSameBytesOtherSeedOtherBytes) {
  const SceneSpec* spec = findScene("hard");
  ASSERT_NE(spec, nullptr);
  SceneGenerator a(*spec, 11), b(*spec, 11), c(*spec, 12);
  Frame fa, fb, fc, fa1;
  renderOrDie(a, 3, fa);
  renderOrDie(b, 3, fb);
  renderOrDie(c, 3, fc);
  renderOrDie(a, 4, fa1);
  EXPECT_TRUE(sameImages(fa, fb));
  EXPECT_EQ(io::writeTruthLine(fa.truth), io::writeTruthLine(fb.truth));
  EXPECT_FALSE(sameImages(fa, fc));
  EXPECT_NE(io::writeTruthLine(fa.truth), io::writeTruthLine(fc.truth));
  EXPECT_FALSE(sameImages(fa, fa1));
  // Rendering another frame in between does not change a frame (frames are independent).
  Frame again;
  renderOrDie(a, 3, again);
  EXPECT_TRUE(sameImages(fa, again));
}

TEST(SceneGenerator, RejectsWrongImageSizes) {
  SceneGenerator gen(*findScene("easy"), 1);
  Image<Rgb8> color(320, 180);
  Image<std::uint16_t> depth(kDepthWidth, kDepthHeight);
  io::TruthFrame truth;
  const Status st = gen.render(0, color.view(), depth.view(), truth);
  EXPECT_EQ(st.code(), Errc::InvalidArgument);
  EXPECT_NE(std::strstr(st.message(), "colour image is 320x180"), nullptr) << st.message();
  Image<Rgb8> color2(kColorWidth, kColorHeight);
  Image<std::uint16_t> empty;
  EXPECT_EQ(gen.render(0, color2.view(), empty.view(), truth).code(), Errc::InvalidArgument);
}

TEST(SceneGenerator, CalibrationIsValidAndD435Like) {
  for (bool distortion : {false, true}) {
    const CameraCalibration c = d435Calibration(distortion);
    EXPECT_TRUE(validateCalibration(c).isOk()) << validateCalibration(c).message();
    EXPECT_NEAR(c.depth.fx, 418.26, 1e-9);
    EXPECT_NEAR(c.color.fx, 454.04, 1e-9);
    EXPECT_NEAR(c.depthToColor.translation[0], 0.01508, 1e-12);
    EXPECT_EQ(c.color.model == DistortionModel::BrownConrady, distortion);
    for (int i : {1, 2, 3, 5, 6, 7}) {
      EXPECT_LT(std::fabs(c.depthToColor.rotation[i]), 3.1e-3);
      EXPECT_GT(std::fabs(c.depthToColor.rotation[i]), 0.0);  // a real, tiny rotation
    }
  }
}

// The core property: for every visible brick of every built-in scene over several seeds,
// the truth agrees with the images the generator drew.
TEST(SceneGenerator, TruthAgreesWithImagesAcrossScenesAndSeeds) {
  const Config config = Config::defaults();
  int checked = 0, noDepth = 0, stacked = 0, whitePlates = 0;
  for (const SceneSpec& spec : builtinScenes()) {
    for (std::uint64_t seed : {1ull, 2ull, 3ull}) {
      SceneGenerator gen(spec, seed);
      const CameraCalibration& calib = gen.calibration();
      for (std::uint32_t index = 0; index < 2; ++index) {
        Frame f;
        renderOrDie(gen, index, f);
        ASSERT_EQ(f.truth.frame, index);
        ASSERT_EQ(f.info.bricks.size(), f.truth.bricks.size());
        for (std::size_t i = 0; i < f.truth.bricks.size(); ++i) {
          const io::TruthBrick& tb = f.truth.bricks[i];
          const BrickInfo& bi = f.info.bricks[i];
          const int cls = config.classIndex(tb.color);
          ASSERT_GE(cls, 0) << tb.color;
          const BrickClass& brick = config.classes[static_cast<std::size_t>(cls)];
          const std::string where = std::string(spec.name) + " seed " + std::to_string(seed) + " frame " +
                                    std::to_string(index) + " brick " + std::to_string(i) + " (" + tb.color + ")";
          // Height of the top above the ground: level * h (stacked bricks at 2h).
          const Eigen::Vector3d c(tb.center[0], tb.center[1], tb.center[2]);
          const double height = f.info.groundNormal.dot(c) + f.info.groundD;
          EXPECT_NEAR(height, bi.level * static_cast<double>(brick.heightM), 1e-6) << where;
          if (bi.level == 2) ++stacked;
          if (!tb.visible) continue;
          ++checked;
          // Inside both images: all four top corners project into the pixel area.
          for (const auto& corner : bi.topCorners) {
            const Eigen::Vector2f pd = projectPoint(calib.depth, Eigen::Vector3f(static_cast<float>(corner[0]),
                                                                                  static_cast<float>(corner[1]),
                                                                                  static_cast<float>(corner[2])));
            EXPECT_TRUE(pd.x() >= -0.5f && pd.y() >= -0.5f && pd.x() <= kDepthWidth - 0.5f && pd.y() <= kDepthHeight - 0.5f)
                << where << " depth corner at " << pd.transpose();
            const Eigen::Vector2f pc = projectPoint(calib.color, toColor(calib, corner));
            EXPECT_TRUE(pc.x() >= -0.5f && pc.y() >= -0.5f && pc.x() <= kColorWidth - 0.5f && pc.y() <= kColorHeight - 0.5f)
                << where << " colour corner at " << pc.transpose();
          }
          // Colour: the centre lands on a pixel of the brick's colour (of no class colour on
          // a white plate).
          const Eigen::Vector2f pc = projectPoint(calib.color, toColor(calib, tb.center));
          const int cu = static_cast<int>(std::lround(pc.x())), cv = static_cast<int>(std::lround(pc.y()));
          ASSERT_TRUE(f.color.view().contains(cu, cv)) << where;
          const Rgb8 px = f.color.at(cu, cv);
          EXPECT_EQ(inClassColor(brick, px), !bi.whitePlate) << where << " pixel (" << cu << "," << cv << ") = " << int(px.r)
                                                             << "," << int(px.g) << "," << int(px.b);
          if (bi.whitePlate) ++whitePlates;
          // Depth: the median of valid samples around the centre is within 4 sigma + 1 cm.
          const Eigen::Vector2f pd = projectPoint(calib.depth, Eigen::Vector3f(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                                                                static_cast<float>(c.z())));
          const int du = static_cast<int>(std::lround(pd.x())), dv = static_cast<int>(std::lround(pd.y()));
          std::vector<double> zs;
          for (int y = dv - 1; y <= dv + 1; ++y)
            for (int x = du - 1; x <= du + 1; ++x)
              if (f.depth.view().contains(x, y) && f.depth.at(x, y) != 0) zs.push_back(f.depth.at(x, y) * calib.depthScaleM);
          if (zs.empty()) {
            ++noDepth;
            continue;
          }
          std::nth_element(zs.begin(), zs.begin() + static_cast<long>(zs.size() / 2), zs.end());
          const double z = zs[zs.size() / 2];
          EXPECT_NEAR(z, c.z(), 4 * gen.depthNoiseRmsM(c.z()) + 0.01) << where;
        }
      }
    }
  }
  std::printf("checked %d visible bricks (%d without depth at the centre), %d stacked\n", checked, noDepth, stacked);
  // The test must have checked plenty: visible bricks, stacked ones, and nearly all with depth.
  EXPECT_GE(checked, 80);
  EXPECT_GE(stacked, 3);
  EXPECT_GE(whitePlates, 3);  // the magnets scene draws them
  EXPECT_LE(noDepth * 20, checked) << noDepth << " of " << checked << " visible bricks had no depth at the centre";
}

TEST(SceneGenerator, EveryBuiltinSceneShowsWhatItsNameSays) {
  const Config config = Config::defaults();
  // sample: all four classes visible and a distractor in every frame.
  SceneGenerator sample(*findScene("sample"), 5);
  for (std::uint32_t index = 0; index < 3; ++index) {
    Frame f;
    renderOrDie(sample, index, f);
    bool seen[4] = {false, false, false, false};
    for (const io::TruthBrick& tb : f.truth.bricks)
      if (tb.visible) seen[config.classIndex(tb.color)] = true;
    EXPECT_TRUE(seen[0] && seen[1] && seen[2] && seen[3]) << "frame " << index;
    EXPECT_GE(f.info.plates, 1);
    EXPECT_GE(f.info.wrongBoxes, 1);
  }
  // hard: oblique; distractors: distractors present; far: beyond 4 m.
  SceneGenerator hard(*findScene("hard"), 5), dis(*findScene("distractors"), 5), far(*findScene("far"), 5);
  Frame f;
  renderOrDie(hard, 0, f);
  EXPECT_GE(f.info.tiltRad, 20 * 3.14159 / 180);
  EXPECT_NE(f.info.ground, Ground::Concrete);
  renderOrDie(dis, 0, f);
  EXPECT_GE(f.info.plates + f.info.wrongBoxes, 3);
  EXPECT_LE(f.truth.bricks.size(), 2u);
  renderOrDie(far, 0, f);
  EXPECT_GE(f.info.altitudeM, 4.0);
}

/// A flat, empty, nadir scene at a fixed height: nothing but ground and sensor noise.
SceneSpec flatGround(double altitudeM) {
  SceneSpec s;
  s.minAltitudeM = s.maxAltitudeM = altitudeM;
  s.dropoutFrac = 0;
  s.holeFrac = 0;
  return s;
}

TEST(SceneGenerator, DepthNoiseRmsMatchesTheModel) {
  for (double z : {1.0, 2.0, 4.0}) {
    SceneGenerator gen(flatGround(z), 77);
    Frame f;
    renderOrDie(gen, 0, f);
    // Nadir: the ground is at exactly z everywhere; fit a plane over a 120x120 patch anyway
    // (as a flat-wall test would) and take the residual RMS.
    Eigen::MatrixXd a(120 * 120, 3);
    Eigen::VectorXd b(120 * 120);
    int n = 0;
    for (int y = 180; y < 300; ++y)
      for (int x = 364; x < 484; ++x) {
        ASSERT_NE(f.depth.at(x, y), 0) << x << "," << y;
        a.row(n) << 1.0, x, y;
        b(n) = f.depth.at(x, y) * 0.001;
        ++n;
      }
    const Eigen::Vector3d coef = a.colPivHouseholderQr().solve(b);
    const double rms = std::sqrt((a * coef - b).squaredNorm() / n);
    const double model = gen.depthNoiseRmsM(z);
    EXPECT_NEAR(model, z * z * 0.08 / (418.26 * 0.04986), 1e-12);
    EXPECT_NEAR(rms, model, 0.25 * model) << "z = " << z;
    EXPECT_NEAR(coef(0), z, 3 * model);
  }
}

TEST(SceneGenerator, GrassIsAGreenHighFrequencyDistractor) {
  // Grass ground: a good part of it passes the teams' green HSV range (BRICKS.md: hue about
  // 44..89; the detector's own default is narrower), and it is far more textured
  // (pixel-to-pixel change) than concrete.
  BrickClass green;
  green.hsv = {HsvBox{44, 89, 80, 255, 40, 255}};
  double inGreen[2] = {0, 0}, texture[2] = {0, 0};
  for (int g = 0; g < 2; ++g) {
    SceneSpec spec = flatGround(3.0);
    spec.groundMask = 1u << static_cast<unsigned>(g == 0 ? Ground::Grass : Ground::Concrete);
    SceneGenerator gen(spec, 21);
    Frame f;
    renderOrDie(gen, 0, f);
    ASSERT_EQ(f.info.ground, g == 0 ? Ground::Grass : Ground::Concrete);
    for (int y = 0; y < kColorHeight; ++y) {
      for (int x = 0; x + 1 < kColorWidth; ++x) {
        inGreen[g] += inClassColor(green, f.color.at(x, y)) ? 1 : 0;
        texture[g] += std::abs(int(f.color.at(x, y).g) - int(f.color.at(x + 1, y).g));
      }
    }
  }
  const double n = double(kColorHeight) * (kColorWidth - 1);
  EXPECT_GT(inGreen[0] / n, 0.3);
  EXPECT_LT(inGreen[1] / n, 0.01);
  EXPECT_GT(texture[0], 2 * texture[1]) << texture[0] / n << " vs " << texture[1] / n;
}

TEST(SceneGenerator, DepthHasTheLeftInvalidBandAndMinimumRange) {
  // The right imager, 50 mm to the right, does not see the leftmost fx * B / z columns.
  SceneGenerator gen(flatGround(2.0), 3);
  Frame f;
  renderOrDie(gen, 0, f);
  const double bandPx = 418.26 * 0.04986 / 2.0;  // 10.4 px at 2 m (invalid where u - band < 0)
  for (int y = 0; y < kDepthHeight; y += 7) {
    for (int x = 0; x < kDepthWidth; x += 3) {
      if (x < bandPx - 0.5) {
        EXPECT_EQ(f.depth.at(x, y), 0) << x << "," << y;
      }
      if (x > bandPx + 0.5) {
        EXPECT_NE(f.depth.at(x, y), 0) << x << "," << y;
      }
    }
  }
  // Nearer than 0.17 m there is no depth at all.
  SceneGenerator tooClose(flatGround(0.12), 3);
  renderOrDie(tooClose, 0, f);
  for (int y = 0; y < kDepthHeight; y += 5)
    for (int x = 0; x < kDepthWidth; x += 5) ASSERT_EQ(f.depth.at(x, y), 0) << x << "," << y;
}

TEST(SceneGenerator, OcclusionBandLiesLeftOfRaisedObjects) {
  // Over many frames, ground pixels just left of a brick's left edge lose depth far more
  // often than those just right of its right edge (the right imager's occlusion shadow).
  SceneSpec spec = *findScene("easy");
  spec.dropoutFrac = 0;
  spec.holeFrac = 0;
  spec.maxTiltRad = 0;
  spec.maxRollRad = 0;
  SceneGenerator gen(spec, 9);
  long leftHoles = 0, rightHoles = 0;
  for (std::uint32_t index = 0; index < 4; ++index) {
    Frame f;
    renderOrDie(gen, index, f);
    const double groundZ = f.info.altitudeM;
    for (int y = 0; y < kDepthHeight; ++y) {
      for (int x = 30; x + 30 < kDepthWidth; ++x) {
        const double z = f.depth.at(x, y) * 0.001;
        if (z == 0 || z > groundZ - 0.15) continue;  // only brick tops
        // A valid raised pixel whose left neighbour is not raised: a left edge.
        const double zl = f.depth.at(x - 1, y) * 0.001;
        if (zl != 0 && zl < groundZ - 0.15) continue;
        for (int k = 1; k <= 3; ++k) leftHoles += f.depth.at(x - k, y) == 0;
      }
      for (int x = 30; x + 30 < kDepthWidth; ++x) {
        const double z = f.depth.at(x, y) * 0.001;
        if (z == 0 || z > groundZ - 0.15) continue;
        const double zr = f.depth.at(x + 1, y) * 0.001;
        if (zr != 0 && zr < groundZ - 0.15) continue;
        for (int k = 1; k <= 3; ++k) rightHoles += f.depth.at(x + k, y) == 0;
      }
    }
  }
  EXPECT_GT(leftHoles, 100);
  EXPECT_GT(leftHoles, 10 * rightHoles) << leftHoles << " vs " << rightHoles;
}

}  // namespace
}  // namespace cuboid::synth
