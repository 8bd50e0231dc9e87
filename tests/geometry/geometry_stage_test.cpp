// SPDX-License-Identifier: MIT
// GeometryStage on ray-cast synthetic scenes: confirmation, rejection, accuracy, memory.
#include "geometry/geometry_stage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "alloc_guard.h"
#include "synthetic_depth.h"

namespace cuboid {
namespace {

using test::SynthBox;
using test::SynthScene;

struct RoiRun {
  RoiOutcome outcome = RoiOutcome::NoDepth;
  std::vector<Detection> detections;
  FrameStats stats;
  RoiDebug debug;
};

// Renders the scene and verifies box `index` with the class `classId` (default: its own).
RoiRun runScene(const SynthScene& scene, std::size_t index, int classId = -1, bool useClassMap = false,
             Config config = Config::defaults()) {
  Image<std::uint16_t> depth;
  scene.renderDepth(depth);
  Image<std::uint8_t> classMap;
  if (useClassMap) scene.renderClassMap(classMap);
  GeometryStage stage;
  const Status st = stage.configure(config, scene.calib);
  EXPECT_TRUE(st.isOk()) << st.message();
  RoiRun run;
  FixedVector<Detection> out(8);
  stage.beginFrame(depth.view().asConst(), run.stats);
  RoiRequest req;
  req.classId = classId >= 0 ? classId : scene.boxes[index].classId;
  scene.colorRoi(index, req.colorRoi);
  if (useClassMap) req.classMap = classMap.view().asConst();
  run.outcome = stage.verify(req, depth.view().asConst(), out, run.stats);
  for (const Detection& d : out) run.detections.push_back(d);
  run.debug = stage.lastRoi();
  return run;
}

float distance(const float a[3], const Point3f& b) {
  const float dx = a[0] - b.x, dy = a[1] - b.y, dz = a[2] - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

SynthScene sceneWithBrick(float cameraHeight, float pitch, SynthBox box) {
  SynthScene s;
  s.cameraHeightM = cameraHeight;
  s.pitchRad = pitch;
  box.b += s.axisB();
  s.boxes.push_back(box);
  return s;
}

TEST(GeometryStage, ConfirmsRedBrickInSlantedView) {
  SynthBox red;
  red.yawRad = 0.4f;
  const SynthScene scene = sceneWithBrick(1.5f, 0.9f, red);
  const RoiRun run = runScene(scene, 0);
  ASSERT_EQ(run.outcome, RoiOutcome::Confirmed) << roiOutcomeName(run.outcome);
  ASSERT_EQ(run.detections.size(), 1u);
  const Detection& d = run.detections[0];
  EXPECT_EQ(d.classId, 0);
  EXPECT_LT(distance(d.centerM, scene.topCenter(0)), 0.02f);
  EXPECT_NEAR(d.sizeM[0], 0.30f, 0.04f);
  EXPECT_NEAR(d.sizeM[1], 0.20f, 0.04f);
  EXPECT_NEAR(d.heightM, 0.20f, 0.02f);
  EXPECT_NEAR(d.yawRad, 0.4f, 0.06f);
  EXPECT_GT(d.score, 0.3f);
}

}  // namespace
}  // namespace cuboid
