// SPDX-License-Identifier: MIT
// Tests of the colour-only and depth-only ablations on small synthetic scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "alloc_guard.h"
#include "detector/ablations.h"
#include "scene_frames.h"

namespace cuboid {
namespace {

using test::SceneFrame;
using test::SynthBox;
using test::SynthScene;

SynthScene sceneWith(std::initializer_list<SynthBox> boxes, float cameraHeightM = 1.5f, float pitchRad = 0.9f) {
  SynthScene s;
  s.cameraHeightM = cameraHeightM;
  s.pitchRad = pitchRad;
  for (SynthBox b : boxes) {
    b.b += s.axisB();
    s.boxes.push_back(b);
  }
  return s;
}

float dist3(const float a[3], const Point3f& b) {
  const float dx = a[0] - b.x, dy = a[1] - b.y, dz = a[2] - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

std::unique_ptr<Detector> make(Result<std::unique_ptr<Detector>> r) {
  EXPECT_TRUE(r.isOk()) << (r.isOk() ? "" : r.status().message());
  return r.isOk() ? std::move(r.value()) : nullptr;
}

// A flat red plate (5 mm high) has a brick's colour and outline but no height: the full
// detector rejects it, the colour-only ablation reports it - which is why geometry is needed.
TEST(ColorOnly, ConfirmsFlatPlateThatFullDetectorRejects) {
  const Config config = Config::defaults();
  SynthBox plate;
  plate.heightM = 0.005f;
  plate.yawRad = 0.3f;
  const SynthScene scene = sceneWith({plate});
  SceneFrame sf;
  sf.render(scene, config);

  auto full = make(Detector::create(config, scene.calib));
  auto colorOnly = make(createColorOnlyDetector(config, scene.calib));
  ASSERT_TRUE(full && colorOnly);
  const FrameResult rf = full->process(sf.frame);
  EXPECT_EQ(rf.detections.size(), 0u);
  EXPECT_GE(rf.regions.size(), 1u);  // the candidate is still reported as a region

  const FrameResult rc = colorOnly->process(sf.frame);
  ASSERT_EQ(rc.detections.size(), 1u);
  const Detection& d = rc.detections[0];
  EXPECT_EQ(d.classId, 0);
  // The centre lies on the ground raised by the class height, on the ray of the pixel.
  const Plane g = scene.ground();
  EXPECT_NEAR(g.signedDistance(Point3f{d.centerM[0], d.centerM[1], d.centerM[2]}), 0.20f, 0.02f);
  EXPECT_NEAR(d.heightM, 0.20f, 1e-6f);
  const Eigen::Vector2f px = projectPoint(scene.calib.color, transformPoint(scene.calib.depthToColor,
                                                                          Eigen::Vector3f(d.centerM[0], d.centerM[1], d.centerM[2])));
  EXPECT_NEAR(px.x(), d.pixel[0], 0.5f);
  EXPECT_NEAR(px.y(), d.pixel[1], 0.5f);
  // Nothing verified it: the plate (0.005 m) is 0.2 m below the reported top.
  EXPECT_GT(dist3(d.centerM, scene.topCenter(0)), 0.10f);
}

TEST(ColorOnly, WithoutGroundReportsRegions) {
  const Config config = Config::defaults();
  const SynthScene scene = sceneWith({SynthBox{}});
  SceneFrame sf;
  sf.render(scene, config);
  for (int y = 0; y < sf.depth.height(); ++y)
    for (int x = 0; x < sf.depth.width(); ++x) sf.depth.at(x, y) = 0;  // no depth at all
  auto colorOnly = make(createColorOnlyDetector(config, scene.calib));
  ASSERT_TRUE(colorOnly);
  const FrameResult r = colorOnly->process(sf.frame);
  EXPECT_EQ(r.detections.size(), 0u);
  EXPECT_EQ(r.regions.size(), 1u);
  EXPECT_EQ(r.stats.get(Counter::NoGround), 1u);
}

// Depth-only finds box tops by geometry alone; the colour read afterwards keeps the red
// brick and drops a grey box of the same size.
TEST(DepthOnly, KeepsColouredTopAndDropsGreyOne) {
  const Config config = Config::defaults();
  SynthBox red;
  red.a = -0.35f;
  SynthBox grey;
  grey.a = 0.35f;
  grey.classId = test::kGreyBox;
  const SynthScene scene = sceneWith({red, grey});
  SceneFrame sf;
  sf.render(scene, config);
  auto depthOnly = make(createDepthOnlyDetector(config, scene.calib));
  ASSERT_TRUE(depthOnly);
  const FrameResult r = depthOnly->process(sf.frame);
  ASSERT_EQ(r.detections.size(), 1u);
  EXPECT_EQ(r.detections[0].classId, 0);
  EXPECT_LT(dist3(r.detections[0].centerM, scene.topCenter(0)), 0.05f);
  EXPECT_EQ(r.regions.size(), 0u);  // no colour candidates: nothing to report as a region
  EXPECT_GE(r.stats.get(Counter::Clusters), 2u);  // the grey top was a geometric candidate
}

TEST(DepthOnly, FlatPlateIsNotATop) {
  const Config config = Config::defaults();
  SynthBox plate;
  plate.heightM = 0.005f;
  const SynthScene scene = sceneWith({plate});
  SceneFrame sf;
  sf.render(scene, config);
  auto depthOnly = make(createDepthOnlyDetector(config, scene.calib));
  ASSERT_TRUE(depthOnly);
  EXPECT_EQ(depthOnly->process(sf.frame).detections.size(), 0u);
}

TEST(Ablations, BadFrameSizeIsCounted) {
  const Config config = Config::defaults();
  const SynthScene scene = sceneWith({SynthBox{}});
  Image<Rgb8> rgb(32, 16);
  Image<std::uint16_t> depth(32, 16);
  Frame f;
  f.rgb = rgb.view().asConst();
  f.depth = depth.view().asConst();
  for (auto* create : {&createColorOnlyDetector, &createDepthOnlyDetector}) {
    auto d = make(create(config, scene.calib));
    ASSERT_TRUE(d);
    const FrameResult r = d->process(f);
    EXPECT_EQ(r.detections.size(), 0u);
    EXPECT_EQ(r.stats.get(Counter::BadFrameSize), 1u);
  }
}

TEST(Ablations, CreateRejectsBadConfigAndCalibration) {
  Config bad = Config::defaults();
  bad.color.minAreaPx = 0;
  CameraCalibration calib = test::d435Calibration();
  EXPECT_FALSE(createColorOnlyDetector(bad, calib).isOk());
  EXPECT_FALSE(createDepthOnlyDetector(bad, calib).isOk());
  calib.depth.fx = std::nan("");
  const auto r = createDepthOnlyDetector(Config::defaults(), calib);
  ASSERT_FALSE(r.isOk());
  EXPECT_NE(std::string(r.status().message()).find("depth.fx"), std::string::npos) << r.status().message();
}

TEST(Ablations, ProcessDoesNotAllocate) {
  const Config config = Config::defaults();
  SynthBox red;
  const SynthScene scene = sceneWith({red});
  SceneFrame sf;
  sf.render(scene, config);
  for (auto* create : {&createColorOnlyDetector, &createDepthOnlyDetector}) {
    auto d = make(create(config, scene.calib));
    ASSERT_TRUE(d);
    std::size_t found = 0;
    const std::size_t allocs = test::countAllocations([&] {
      for (int i = 0; i < 5; ++i) found += d->process(sf.frame).detections.size();
    });
    EXPECT_EQ(allocs, 0u);
    EXPECT_EQ(found, 5u);  // the red brick every time (colour-only and depth-only alike)
  }
}

}  // namespace
}  // namespace cuboid
