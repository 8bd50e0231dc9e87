// SPDX-License-Identifier: MIT
// GeometryStage on ray-cast synthetic scenes: confirmation, rejection, accuracy, memory.
#include "geometry/geometry_stage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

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

// Renders the scene and verifies the colour box `roi` with the class `classId`.
// groundLabel: with the class map, a label given to every pixel of no class (ground that
// reads as a brick's colour).
// rimPx: every pixel of no class within rimPx (a square) of a class pixel takes its label,
// the rim of a brick's colour that a real colour camera's blur and demosaicing add.
RoiRun runRoi(const SynthScene& scene, int classId, const int roi[4], bool useClassMap = false,
              const Config& config = Config::defaults(), std::uint8_t groundLabel = 0, int rimPx = 0) {
  Image<std::uint16_t> depth;
  scene.renderDepth(depth);
  Image<std::uint8_t> classMap;
  if (useClassMap) scene.renderClassMap(classMap);
  if (rimPx > 0) {
    Image<std::uint8_t> crisp(classMap.width(), classMap.height());
    for (int y = 0; y < classMap.height(); ++y)
      for (int x = 0; x < classMap.width(); ++x) crisp.at(x, y) = classMap.at(x, y);
    for (int y = 0; y < classMap.height(); ++y)
      for (int x = 0; x < classMap.width(); ++x)
        for (int dy = -rimPx; dy <= rimPx && classMap.at(x, y) == 0; ++dy)
          for (int dx = -rimPx; dx <= rimPx; ++dx) {
            const int u = x + dx, v = y + dy;
            if (u >= 0 && v >= 0 && u < classMap.width() && v < classMap.height() && crisp.at(u, v) != 0) {
              classMap.at(x, y) = crisp.at(u, v);
              break;
            }
          }
  }
  for (int y = 0; groundLabel != 0 && y < classMap.height(); ++y) {
    std::uint8_t* row = classMap.row(y);
    for (int x = 0; x < classMap.width(); ++x) row[x] = row[x] == 0 ? groundLabel : row[x];
  }
  GeometryStage stage;
  const Status st = stage.configure(config, scene.calib);
  EXPECT_TRUE(st.isOk()) << st.message();
  RoiRun run;
  FixedVector<Detection> out(8);
  stage.beginFrame(depth.view().asConst(), run.stats);
  RoiRequest req;
  req.classId = classId;
  std::copy(roi, roi + 4, req.colorRoi);
  if (useClassMap) req.classMap = classMap.view().asConst();
  run.outcome = stage.verify(req, depth.view().asConst(), out, run.stats);
  for (const Detection& d : out) run.detections.push_back(d);
  run.debug = stage.lastRoi();
  return run;
}

// Renders the scene and verifies box `index` (its default enlarged colour box) with the
// class `classId` (default: its own).
RoiRun runScene(const SynthScene& scene, std::size_t index, int classId = -1, bool useClassMap = false,
                const Config& config = Config::defaults()) {
  int roi[4];
  scene.colorRoi(index, roi);
  return runRoi(scene, classId >= 0 ? classId : scene.boxes[index].classId, roi, useClassMap, config);
}

float distance(const float a[3], const Point3f& b) {
  const float dx = a[0] - b.x, dy = a[1] - b.y, dz = a[2] - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// The union of the default colour boxes of boxes i and j: one candidate over both.
void unionRoi(const SynthScene& scene, std::size_t i, std::size_t j, int out[4]) {
  int a[4], b[4];
  scene.colorRoi(i, a);
  scene.colorRoi(j, b);
  out[0] = std::min(a[0], b[0]);
  out[1] = std::min(a[1], b[1]);
  out[2] = std::max(a[2], b[2]);
  out[3] = std::max(a[3], b[3]);
}

// True when all 8 corners of box i project inside the colour image (4 px margin).
bool fullyInColour(const SynthScene& scene, std::size_t i) {
  int roi[4];
  scene.colorRoi(i, roi, 0.0f, 0);
  return roi[0] >= 4 && roi[1] >= 4 && roi[2] <= scene.calib.color.width - 5 && roi[3] <= scene.calib.color.height - 5;
}

SynthScene sceneWithBrick(float cameraHeight, float pitch, SynthBox box) {
  SynthScene s;
  s.cameraHeightM = cameraHeight;
  s.pitchRad = pitch;
  box.b += s.axisB();
  s.boxes.push_back(box);
  return s;
}

// A brick of class `classId`, `lengthM` long (0.2 m wide and high), at yaw `yawRad`.
SynthBox brickOf(int classId, float lengthM, float yawRad) {
  SynthBox box;
  box.classId = classId;
  box.lengthM = lengthM;
  box.yawRad = yawRad;
  return box;
}

// `brick` seen from cameraHeight above the ground, pitched down by `pitch`, and a copy of it
// shifted by `along` its length and `across` its width (two touching bricks of one class).
SynthScene sceneWithPair(float cameraHeight, float pitch, const SynthBox& brick, float along, float across,
                         std::uint64_t seed) {
  SynthScene scene = sceneWithBrick(cameraHeight, pitch, brick);
  SynthBox second = brick;
  const float c = std::cos(brick.yawRad), s = std::sin(brick.yawRad);
  second.a = scene.boxes[0].a + along * c - across * s;
  second.b = scene.boxes[0].b + along * s + across * c;
  scene.boxes.push_back(second);
  scene.seed = seed;
  return scene;
}

// Verifies the pair of sceneWithPair() as one candidate over both (their colour boxes' union).
RoiRun runPair(const SynthScene& scene) {
  int roi[4];
  unionRoi(scene, 0, 1, roi);
  return runRoi(scene, scene.boxes[0].classId, roi, true, Config::defaults());
}

TEST(GeometryStage, LastRoiCentroidIsTheMeanOfItsPointsUntilTheNextRoi) {
  // lastRoi() sums the centroid's x and y when asked: it must be the ROI's points' mean (z:
  // the mean depth), the same however often it is asked, and gone after an ROI without points.
  SynthBox red;
  const SynthScene scene = sceneWithBrick(1.5f, 0.9f, red);
  Image<std::uint16_t> depth;
  scene.renderDepth(depth);
  GeometryStage stage;
  ASSERT_TRUE(stage.configure(Config::defaults(), scene.calib).isOk());
  FrameStats stats;
  FixedVector<Detection> out(8);
  stage.beginFrame(depth.view().asConst(), stats);
  RoiRequest req;
  req.classId = 0;
  scene.colorRoi(0, req.colorRoi);
  ASSERT_EQ(stage.verify(req, depth.view().asConst(), out, stats), RoiOutcome::Confirmed);
  const Point3f c = stage.lastRoi().centroid;
  EXPECT_EQ(c.z, stage.lastRoi().meanDepthM);
  EXPECT_EQ(stage.lastRoi().centroid.x, c.x);
  EXPECT_EQ(stage.lastRoi().centroid.y, c.y);
  // The box holds the brick and the ground around it: their mean is near the brick.
  const Point3f top = scene.topCenter(0);
  EXPECT_LT(std::fabs(c.x - top.x), 0.3f);
  EXPECT_LT(std::fabs(c.y - top.y), 0.3f);
  EXPECT_GT(stage.lastRoi().points, 100);
  // An ROI off the image has no points, and no centroid.
  RoiRequest none = req;
  none.colorRoi[0] = none.colorRoi[2] = -50;
  EXPECT_EQ(stage.verify(none, depth.view().asConst(), out, stats), RoiOutcome::NoDepth);
  EXPECT_EQ(stage.lastRoi().centroid.x, 0.0f);
  EXPECT_EQ(stage.lastRoi().centroid.y, 0.0f);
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


// Centre error of verified tops against truth, by distance (issue 4: mean < 2 cm at <= 3 m).
// Each configuration is a camera height and pitch; bricks of three classes at several yaws
// and seeds stand where the optical axis meets the ground.
void centreErrorSweep(bool useClassMap) {
  struct View {
    float height, pitch;
  };
  // Views beyond 3 m are measured and printed (recall, error) but not held to the target.
  const View views[] = {{1.0f, 1.2f}, {1.5f, 0.9f}, {2.0f, 1.0f}, {2.5f, 0.9f}, {3.0f, 1.3f},
                        {3.5f, 1.0f}, {4.5f, 1.2f}, {5.5f, 1.3f}};
  const float lengths[3] = {0.30f, 0.60f, 1.20f};
  for (const View& view : views) {
    int tried = 0, confirmed = 0;
    double sumError = 0, maxError = 0, sumRange = 0;
    for (int cls = 0; cls < 3; ++cls) {
      for (int k = 0; k < 4; ++k) {
        SynthBox box;
        box.classId = cls;
        box.lengthM = lengths[cls];
        box.yawRad = -1.2f + 0.7f * static_cast<float>(k);
        box.a = 0.05f * static_cast<float>(k - 2);
        SynthScene scene = sceneWithBrick(view.height, view.pitch, box);
        scene.seed = static_cast<std::uint64_t>(100 + cls * 10 + k);
        const RoiRun run = runScene(scene, 0, -1, useClassMap);
        if (!fullyInColour(scene, 0)) {
          // The top is cut by the colour image border: it must not be confirmed.
          EXPECT_NE(run.outcome, RoiOutcome::Confirmed) << "partial top confirmed: camera " << view.height << " m, pitch "
                                                        << view.pitch << ", class " << cls << ", yaw " << box.yawRad;
          continue;
        }
        ++tried;
        const bool far = view.height > 3.1f;
        if (far && (run.outcome != RoiOutcome::Confirmed || run.detections.size() != 1)) {
          if (std::getenv("CUBOID_VERBOSE") != nullptr)
            std::printf("  far miss class %d: %s clusters %d verdict %d L %.3f W %.3f H %.3f pts %d\n", cls,
                        roiOutcomeName(run.outcome), run.debug.clustersTested, static_cast<int>(run.debug.verdicts[0]),
                        static_cast<double>(run.debug.lengthM[0]), static_cast<double>(run.debug.widthM[0]),
                        static_cast<double>(run.debug.heightM[0]), run.debug.points);
          continue;
        }
        if (run.outcome != RoiOutcome::Confirmed || run.detections.size() != 1) {
          ADD_FAILURE() << "h=" << view.height << " pitch=" << view.pitch << " class " << cls << " k " << k << ": "
                        << roiOutcomeName(run.outcome) << " verdict " << static_cast<int>(run.debug.verdicts[0])
                        << " L " << run.debug.lengthM[0] << " W " << run.debug.widthM[0] << " H "
                        << run.debug.heightM[0] << " clusters " << run.debug.clustersTested;
          continue;
        }
        ++confirmed;
        if (std::getenv("CUBOID_VERBOSE") != nullptr)
          std::printf("  class %d yaw %+.2f: L %.3f W %.3f H %.3f score %.2f\n", cls, static_cast<double>(box.yawRad),
                    static_cast<double>(run.detections[0].sizeM[0]), static_cast<double>(run.detections[0].sizeM[1]),
                    static_cast<double>(run.detections[0].heightM), static_cast<double>(run.detections[0].score));
        const Point3f truth = scene.topCenter(0);
        const double err = distance(run.detections[0].centerM, truth);
        sumError += err;
        maxError = std::max(maxError, err);
        sumRange += std::sqrt(static_cast<double>(truth.x * truth.x + truth.y * truth.y + truth.z * truth.z));
      }
    }
    if (view.height > 3.1f) {
      std::printf("[ centre%s ] range %.2f m: %d/%d confirmed, centre error mean %.4f m max %.4f m (not asserted)\n",
                  useClassMap ? " +map" : "",
                  confirmed ? sumRange / confirmed : 0.0, confirmed, tried, confirmed ? sumError / confirmed : 0.0, maxError);
      continue;
    }
    ASSERT_GT(confirmed, 0);
    const double mean = sumError / confirmed;
    std::printf("[ centre%s ] range %.2f m: %d/%d confirmed, centre error mean %.4f m max %.4f m\n",
                useClassMap ? " +map" : "", sumRange / confirmed,
                confirmed, tried, mean, maxError);
    EXPECT_LT(mean, 0.02);
  }
}

TEST(GeometryStage, CentreErrorByDistance) { centreErrorSweep(false); }
TEST(GeometryStage, CentreErrorByDistanceWithClassMap) { centreErrorSweep(true); }

TEST(GeometryStage, RejectsFlatPlateOfBrickColour) {
  SynthBox plate;
  plate.heightM = 0.01f;
  for (float cameraHeight : {1.5f, 3.0f, 4.5f}) {
    const SynthScene scene = sceneWithBrick(cameraHeight, 0.9f, plate);
    for (bool map : {false, true}) {
      const RoiRun run = runScene(scene, 0, 0, map);
      EXPECT_NE(run.outcome, RoiOutcome::Confirmed) << "camera " << cameraHeight << " m, map " << map;
      EXPECT_TRUE(run.detections.empty());
    }
  }
}

TEST(GeometryStage, RejectsBoxesOfWrongSize) {
  const struct {
    float length, width, height;
  } wrong[] = {{0.45f, 0.20f, 0.20f}, {0.30f, 0.32f, 0.20f}, {0.30f, 0.20f, 0.30f}, {0.16f, 0.16f, 0.20f},
               {0.30f, 0.20f, 0.12f}};
  for (const auto& w : wrong) {
    SynthBox box;
    box.lengthM = std::max(w.length, w.width);
    box.widthM = std::min(w.length, w.width);
    box.heightM = w.height;
    box.yawRad = 0.3f;
    // Near (2 m range) without, and far (about 3.7 m range) with the class map.
    const SynthScene near = sceneWithBrick(1.6f, 1.0f, box);
    const RoiRun run = runScene(near, 0, 0);
    EXPECT_NE(run.outcome, RoiOutcome::Confirmed) << w.length << " x " << w.width << " x " << w.height;
    const SynthScene far = sceneWithBrick(3.0f, 1.0f, box);
    const RoiRun farRun = runScene(far, 0, 0, true);
    EXPECT_NE(farRun.outcome, RoiOutcome::Confirmed) << "far: " << w.length << " x " << w.width << " x " << w.height
                                                    << " measured " << farRun.debug.lengthM[0] << " x "
                                                    << farRun.debug.widthM[0] << " h " << farRun.debug.heightM[0] << " clusters " << farRun.debug.clustersTested << " det " << (farRun.detections.empty() ? 0.0f : farRun.detections[0].sizeM[0]) << " x " << (farRun.detections.empty() ? 0.0f : farRun.detections[0].sizeM[1]);
  }
}

// The quarter-metre cube and a red brick, each alone on the ground in the same view: `count`
// views from camera heights baseHeight .. baseHeight + 0.6 m, pitches 0.8 rad and up, yaws
// -0.9 rad and up, seeds seedBase + k. Views where either box is cut by the colour border
// are skipped; `views` counts the rest, `cubes` and `bricks` the confirmed ones.
struct CubeVsBrick {
  int views = 0, cubes = 0, bricks = 0;
};
CubeVsBrick cubesAndBricks(int count, float baseHeight, std::uint64_t seedBase) {
  CubeVsBrick r;
  for (int k = 0; k < count; ++k) {
    const float height = baseHeight + 0.2f * static_cast<float>(k % 4), pitch = 0.8f + 0.1f * static_cast<float>(k / 4);
    SynthBox cube;
    cube.lengthM = cube.widthM = cube.heightM = 0.25f;
    cube.yawRad = -0.9f + 0.35f * static_cast<float>(k);
    SynthScene withCube = sceneWithBrick(height, pitch, cube);
    withCube.seed = seedBase + static_cast<std::uint64_t>(k);
    SynthBox red;
    red.yawRad = cube.yawRad;
    SynthScene withBrick = sceneWithBrick(height, pitch, red);
    withBrick.seed = withCube.seed;
    if (!fullyInColour(withCube, 0) || !fullyInColour(withBrick, 0)) continue;
    ++r.views;
    r.cubes += runScene(withCube, 0, 0, true).outcome == RoiOutcome::Confirmed;
    r.bricks += runScene(withBrick, 0, 0, true).outcome == RoiOutcome::Confirmed;
  }
  return r;
}

// The 0.25 m cube of the brief's distractors is within every size tolerance of the red
// brick (0.3 x 0.2 x 0.2) at 3.5-4.5 m; only its top, 5 cm above a brick's, tells it apart.
// The median of a top is biased low, if anything (the band is longer below), so above the
// level only the median's own noise is allowed there, not the quarter sigma kept below it.
// The red bricks of the same views are all still confirmed.
TEST(GeometryStage, RejectsTheQuarterMetreCubeAtMidRange) {
  const CubeVsBrick r = cubesAndBricks(8, 2.4f, 900);
  EXPECT_GE(r.views, 6);
  // Measured: 1 of 8 (5 of 8 with the quarter sigma above the level as well).
  EXPECT_LE(r.cubes, 1) << "of " << r.views;
  EXPECT_EQ(r.bricks, r.views);
}

// Farther out (4-5 m) the height band takes in the cube's side faces, whose points pull the
// cluster's median down to a brick's; the median of the points inside the top's inner half
// (step 10b') is the top's own. There the 5 cm are under a sigma of depth noise, so only
// some cubes are told apart; the red bricks of the same views are all still confirmed.
TEST(GeometryStage, RejectsTheQuarterMetreCubeByItsInnerTop) {
  const CubeVsBrick r = cubesAndBricks(12, 3.0f, 950);
  EXPECT_GE(r.views, 8);
  // Measured: 4 of 12 (6 of 12 without step 10b').
  EXPECT_LE(r.cubes, 4) << "of " << r.views;
  EXPECT_EQ(r.bricks, r.views);
}

// Near by (1.3-2.6 m) the band above the level is narrow (2.5 sigma is 1-3 cm), and the cube's
// top, 5 cm above a brick's, lies mostly above it: the cluster is the top's lower tail and the
// side faces' upper band, with a brick's median, and the inner top's median (step 10b') is
// cut by the same band. Step 10b'''' counts all of the ROI's points over the inner half:
// 0 of these 12 cubes are confirmed (4 without it), and all 12 bricks.
TEST(GeometryStage, RejectsTheQuarterMetreCubeNearBy) {
  const CubeVsBrick r = cubesAndBricks(12, 1.0f, 2600);
  EXPECT_GE(r.views, 8);
  std::printf("[ near cube ] %d views: %d cubes, %d bricks confirmed\n", r.views, r.cubes, r.bricks);
  EXPECT_EQ(r.cubes, 0) << "of " << r.views;
  EXPECT_EQ(r.bricks, r.views);
}

TEST(GeometryStage, ConfirmsBrickOnBrick) {
  SynthScene scene;
  scene.cameraHeightM = 1.8f;
  scene.pitchRad = 1.1f;
  SynthBox lower;
  lower.classId = 1;
  lower.lengthM = 0.6f;
  lower.b = scene.axisB();
  SynthBox upper;
  upper.b = scene.axisB();
  upper.baseM = 0.2f;
  upper.yawRad = 0.2f;
  scene.boxes = {lower, upper};
  const RoiRun run = runScene(scene, 1);
  ASSERT_EQ(run.outcome, RoiOutcome::Confirmed) << roiOutcomeName(run.outcome);
  ASSERT_EQ(run.detections.size(), 1u);
  EXPECT_NEAR(run.detections[0].heightM, 0.40f, 0.03f);
  EXPECT_LT(distance(run.detections[0].centerM, scene.topCenter(1)), 0.02f);
}

TEST(GeometryStage, UsesFrameGroundWhenRoiHasNone) {
  // Close nadir view of a long brick; the ground around it gives no depth inside the
  // ROI (dark or shiny ground), so only the frame's ground can tell the height.
  SynthBox blue;
  blue.classId = 2;
  blue.lengthM = 1.2f;
  SynthScene scene = sceneWithBrick(1.4f, 1.5707f, blue);
  Image<std::uint16_t> depth;
  Image<std::uint8_t> labels;
  scene.renderDepth(depth, &labels);
  GeometryStage stage;
  ASSERT_TRUE(stage.configure(Config::defaults(), scene.calib).isOk());
  FrameStats stats;
  RoiRequest req;
  req.classId = 2;
  scene.colorRoi(0, req.colorRoi);
  const PixelBox box = stage.registration().colorRoiToDepthBox(req.colorRoi, 0.15f, 8.0f);
  for (int v = box.y0; v <= box.y1; ++v)
    for (int u = box.x0; u <= box.x1; ++u)
      if (labels.at(u, v) == 1) depth.at(u, v) = 0;
  stage.beginFrame(depth.view().asConst(), stats);
  ASSERT_NE(stage.frameGround(), nullptr);
  FixedVector<Detection> out(4);
  const RoiOutcome outcome = stage.verify(req, depth.view().asConst(), out, stats);
  ASSERT_EQ(outcome, RoiOutcome::Confirmed) << roiOutcomeName(outcome);
  EXPECT_EQ(stage.lastRoi().groundSource, GroundSource::Frame);
  EXPECT_EQ(stats.get(Counter::FrameGroundFallback), 1u);
  EXPECT_LT(distance(out[0].centerM, scene.topCenter(0)), 0.02f);

  // Without a frame ground the same ROI has nothing to stand on.
  GeometryStage blind;
  ASSERT_TRUE(blind.configure(Config::defaults(), scene.calib).isOk());
  Image<std::uint16_t> empty(depth.width(), depth.height());
  blind.beginFrame(empty.view().asConst(), stats);
  EXPECT_EQ(blind.frameGround(), nullptr);
  out.clear();
  EXPECT_NE(blind.verify(req, depth.view().asConst(), out, stats), RoiOutcome::Confirmed);
}

TEST(GeometryStage, RejectsTopCutByImageBorder) {
  SynthBox green;
  green.classId = 1;
  green.lengthM = 0.6f;
  SynthScene scene = sceneWithBrick(1.2f, 1.2f, green);
  // Slide the brick until its top crosses the left border of both images.
  scene.boxes[0].a = -0.62f;
  const RoiRun run = runScene(scene, 0);
  EXPECT_NE(run.outcome, RoiOutcome::Confirmed);
  EXPECT_TRUE(run.detections.empty());
}

TEST(GeometryStage, DegenerateInputNeverConfirms) {
  const CameraCalibration calib = test::d435Calibration();
  GeometryStage stage;
  ASSERT_TRUE(stage.configure(Config::defaults(), calib).isOk());
  FrameStats stats;
  FixedVector<Detection> out(4);
  RoiRequest req;
  req.classId = 0;
  req.colorRoi[0] = 100;
  req.colorRoi[1] = 100;
  req.colorRoi[2] = 200;
  req.colorRoi[3] = 200;
  Image<std::uint16_t> zeros(calib.depth.width, calib.depth.height);
  stage.beginFrame(zeros.view().asConst(), stats);
  EXPECT_EQ(stage.frameGround(), nullptr);
  EXPECT_EQ(stage.verify(req, zeros.view().asConst(), out, stats), RoiOutcome::NoDepth);
  // Wrong image size, empty view, bad class, inverted and off-image boxes.
  Image<std::uint16_t> small(10, 10);
  EXPECT_EQ(stage.verify(req, small.view().asConst(), out, stats), RoiOutcome::NoDepth);
  EXPECT_EQ(stage.verify(req, ImageView<const std::uint16_t>{}, out, stats), RoiOutcome::NoDepth);
  RoiRequest bad = req;
  bad.classId = 7;
  EXPECT_EQ(stage.verify(bad, zeros.view().asConst(), out, stats), RoiOutcome::NoDepth);
  bad = req;
  bad.colorRoi[2] = 50;
  EXPECT_EQ(stage.verify(bad, zeros.view().asConst(), out, stats), RoiOutcome::NoDepth);
  bad = req;
  bad.colorRoi[0] = 5000;
  bad.colorRoi[2] = 6000;
  EXPECT_EQ(stage.verify(bad, zeros.view().asConst(), out, stats), RoiOutcome::NoDepth);
  // A constant-depth wall one pixel wide: collinear points.
  Image<std::uint16_t> line(calib.depth.width, calib.depth.height);
  for (int v = 0; v < line.height(); ++v) line.at(424, v) = 2000;
  stage.beginFrame(line.view().asConst(), stats);
  EXPECT_EQ(stage.frameGround(), nullptr);
  req.colorRoi[0] = 0;
  req.colorRoi[2] = 639;
  req.colorRoi[1] = 0;
  req.colorRoi[3] = 359;
  EXPECT_NE(stage.verify(req, line.view().asConst(), out, stats), RoiOutcome::Confirmed);
  EXPECT_TRUE(out.empty());
}

TEST(GeometryStage, TooCloseIsReportedAsSuch) {
  SynthBox red;
  const SynthScene scene = sceneWithBrick(0.45f, 1.5707f, red);
  const RoiRun run = runScene(scene, 0);
  EXPECT_EQ(run.outcome, RoiOutcome::TooClose);
  EXPECT_EQ(run.stats.get(Counter::TooClose), 1u);
}

TEST(GeometryStage, ConfigureRejectsBadCalibration) {
  CameraCalibration calib = test::d435Calibration();
  calib.depth.fx = std::nan("");
  GeometryStage stage;
  const Status st = stage.configure(Config::defaults(), calib);
  EXPECT_FALSE(st.isOk());
  EXPECT_NE(std::string(st.message()).find("depth.fx"), std::string::npos) << st.message();
  Config config = Config::defaults();
  config.geometry.noiseSigmas = -1;
  const Status st2 = stage.configure(config, test::d435Calibration());
  EXPECT_NE(std::string(st2.message()).find("geometry.noiseSigmas"), std::string::npos) << st2.message();
}

TEST(GeometryStage, ClassMapSplitsTouchingBricksOfTwoColours) {
  SynthScene scene;
  scene.cameraHeightM = 1.6f;
  scene.pitchRad = 1.1f;
  SynthBox red;
  red.b = scene.axisB();
  red.a = -0.15f;
  SynthBox green;
  green.classId = 1;
  green.lengthM = 0.6f;
  green.yawRad = 1.5707963f;
  green.b = scene.axisB();
  green.a = 0.1f;  // touches the red brick's side
  scene.boxes = {red, green};
  const RoiRun withMap = runScene(scene, 0, 0, true);
  ASSERT_EQ(withMap.outcome, RoiOutcome::Confirmed) << roiOutcomeName(withMap.outcome);
  ASSERT_EQ(withMap.detections.size(), 1u);
  EXPECT_LT(distance(withMap.detections[0].centerM, scene.topCenter(0)), 0.02f);
  const RoiRun without = runScene(scene, 0, 0, false);
  EXPECT_NE(without.outcome, RoiOutcome::Confirmed) << "merged tops should not fit a red brick";
  // The green brick's ROI verified as red with the class map: no red points on top.
  const RoiRun wrongColour = runScene(scene, 1, 0, true);
  EXPECT_NE(wrongColour.outcome, RoiOutcome::Confirmed);
}

// A white magnet plate across the whole width (BRICKS.md) is not the brick's colour, so the
// class map cuts the top in two; the pieces are rejoined (step 10f) and the centre is the
// whole top's. Red (pieces 0.075 m long) and green, near and far, several yaws, seen from
// nearly above (in slanted views the side face below the plate, in the brick's colour,
// may still connect the pieces).
TEST(GeometryStage, RejoinsATopCutByAPlateOfAnotherColour) {
  int views = 0, lostWithoutJoin = 0;
  for (const int classId : {0, 1}) {
    for (const float height : {1.5f, 3.5f}) {
      for (const float yaw : {0.0f, 0.7f, 1.4f}) {
        SynthScene scene;
        scene.cameraHeightM = height;
        scene.pitchRad = 1.5f;
        SynthBox box;
        box.classId = classId;
        box.lengthM = classId == 0 ? 0.30f : 0.60f;
        box.yawRad = yaw;
        box.b = scene.axisB();
        box.plateLengthM = 0.15f;
        scene.boxes = {box};
        const RoiRun run = runScene(scene, 0, -1, /*useClassMap=*/true);
        ASSERT_EQ(run.outcome, RoiOutcome::Confirmed)
            << "class " << classId << " height " << height << " yaw " << yaw << ": " << run.debug.clustersTested
            << " clusters tested, the first " << run.debug.lengthM[0] << " x " << run.debug.widthM[0];
        ASSERT_EQ(run.detections.size(), 1u);
        EXPECT_LT(distance(run.detections[0].centerM, scene.topCenter(0)), 0.03f);
        EXPECT_NEAR(run.detections[0].sizeM[0], box.lengthM, 0.25f * box.lengthM);
        // Without the join (geometry.maxPlateGapM = 0) each piece is too short. (Where the
        // noise-grown cluster distance bridges the plate, at 3.5 m, or a view keeps a strip
        // of the brick's colour across, the pieces come as one cluster anyway.)
        Config off = Config::defaults();
        off.geometry.maxPlateGapM = 0;
        if (runScene(scene, 0, -1, true, off).outcome != RoiOutcome::Confirmed) {
          ++lostWithoutJoin;
          EXPECT_GE(run.stats.get(Counter::JoinedPieces), 1u) << "class " << classId << " height " << height;
        }
        ++views;
      }
    }
  }
  EXPECT_EQ(views, 12);
  EXPECT_GE(lostWithoutJoin, 6) << "the plate no longer cuts the tops in these views";
}

// The frame's ground shows the depth noise actually present: clearly noisier than
// configured, the tests use the measured RMS (capped at maxNoiseGain x), never less than
// configured, and not at all with maxNoiseGain = 1.
TEST(GeometryStage, MeasuresTheDepthNoiseOnTheGround) {
  const float cfg = Config::defaults().geometry.noiseRmsAt1mM;
  auto measured = [](float sceneNoise, const Config& config) {
    SynthScene scene;
    scene.cameraHeightM = 3.0f;
    scene.pitchRad = 1.0f;
    scene.noiseRmsAt1mM = sceneNoise;
    SynthBox box;
    box.b = scene.axisB();
    scene.boxes = {box};
    Image<std::uint16_t> depth;
    scene.renderDepth(depth);
    GeometryStage stage;
    EXPECT_TRUE(stage.configure(config, scene.calib).isOk());
    FrameStats stats;
    stage.beginFrame(depth.view().asConst(), stats);
    EXPECT_NE(stage.frameGround(), nullptr);
    EXPECT_EQ(stats.get(Counter::NoisierDepth), stage.noiseRmsAt1mM() > config.geometry.noiseRmsAt1mM ? 1u : 0u);
    // Tops are confirmed as far as the noise is what it is at maxConfirmRangeM otherwise.
    EXPECT_FLOAT_EQ(stage.confirmRangeM(), config.geometry.maxConfirmRangeM *
                                               std::sqrt(config.geometry.noiseRmsAt1mM / stage.noiseRmsAt1mM()));
    return stage.noiseRmsAt1mM();
  };
  const Config defaults = Config::defaults();
  EXPECT_EQ(measured(0.0f, defaults), cfg);          // exact depth: the configured floor
  EXPECT_EQ(measured(cfg, defaults), cfg);           // as configured: within the 25% margin
  EXPECT_NEAR(measured(2.0f * cfg, defaults), 2.0f * cfg, 0.25f * cfg);
  EXPECT_EQ(measured(6.0f * cfg, defaults), 3.0f * cfg);  // capped at maxNoiseGain
  Config off = defaults;
  off.geometry.maxNoiseGain = 1;
  EXPECT_EQ(measured(2.0f * cfg, off), cfg);
}

// Pieces with ground between them are not one top: a red block as short as a piece
// (0.075 m) lies in line with a red brick cut by its plate, a plate's length (0.15 m) of
// ground before it. Block and near piece make a brick's outline as well as the two pieces
// do; the ground seen between them must keep them apart, so that the brick is found (with
// the block on either side, so that it is tried first in one of the two layouts).
TEST(GeometryStage, JoinsOnlyPiecesWithThePlateBetween) {
  for (const float side : {-1.0f, 1.0f}) {
    SynthScene scene;
    scene.cameraHeightM = 1.5f;
    scene.pitchRad = 1.5f;
    SynthBox block, brick;
    block.yawRad = brick.yawRad = 0.7f;
    block.lengthM = 0.075f;
    brick.a = 0.1f;
    brick.b = scene.axisB();
    const float off = side * (0.15f + 0.15f + 0.5f * 0.075f);
    block.a = brick.a + off * std::cos(0.7f);
    block.b = brick.b + off * std::sin(0.7f);
    brick.plateLengthM = 0.15f;
    scene.boxes = {block, brick};
    int both[4];
    unionRoi(scene, 0, 1, both);
    const RoiRun run = runRoi(scene, 0, both, true);
    ASSERT_EQ(run.detections.size(), 1u) << "side " << side;
    EXPECT_LT(distance(run.detections[0].centerM, scene.topCenter(1)), 0.03f) << "side " << side;
    EXPECT_GE(run.stats.get(Counter::JoinedPieces), 1u);
  }
}

// Two bricks of one colour laid side by side (2 mm apart, the second shifted along its
// length) come as one cluster twice a brick wide; it must be cut into the two bricks.
TEST(GeometryStage, SplitsTouchingBricksOfOneColour) {
  for (const float shift : {0.0f, 0.06f}) {
    for (const bool useMap : {false, true}) {
      SynthScene scene;
      scene.cameraHeightM = 1.6f;
      scene.pitchRad = 1.1f;
      SynthBox left, right;
      left.yawRad = right.yawRad = 0.3f;
      const float c = std::cos(0.3f), s = std::sin(0.3f), off = 0.5f * (0.20f + 0.002f);
      left.a = s * off;
      left.b = scene.axisB() - c * off;
      right.a = -s * off + c * shift;
      right.b = scene.axisB() + c * off + s * shift;
      scene.boxes = {left, right};
      // One colour box over both bricks.
      int both[4];
      unionRoi(scene, 0, 1, both);
      const RoiRun run = runRoi(scene, 0, both, useMap);
      const RoiDebug& dbg = run.debug;
      ASSERT_EQ(run.outcome, RoiOutcome::Confirmed) << "shift " << shift << " map " << useMap << ": cluster 0 measured "
                                                    << dbg.lengthM[0] << " x " << dbg.widthM[0] << " h " << dbg.heightM[0]
                                                    << ", verdict " << static_cast<int>(dbg.verdicts[0]) << ", "
                                                    << dbg.clustersTested << " clusters tested";
      ASSERT_EQ(run.detections.size(), 2u) << "shift " << shift << " map " << useMap;
      EXPECT_GE(run.stats.get(Counter::SplitClusters), 1u);
      for (std::size_t i = 0; i < 2; ++i) {
        float best = 1e9f;
        for (const Detection& d : run.detections) best = std::min(best, distance(d.centerM, scene.topCenter(i)));
        EXPECT_LT(best, 0.03f) << "brick " << i << " shift " << shift << " map " << useMap;
      }
      // With splitting off, the pair is one oversized top and nothing is confirmed.
      Config off1 = Config::defaults();
      off1.geometry.maxSplitBricks = 1;
      EXPECT_NE(runRoi(scene, 0, both, useMap, off1).outcome, RoiOutcome::Confirmed);
    }
  }
}

// Far away the noise band takes in the bricks' side faces, which lie on the camera's side
// of the top, and the outline's centre drifts towards the camera. The silhouette centre
// (geometry.silhouetteNoiseRatio) must remove that drift for drone-like views (55-70 deg
// down, about 6 m range): mean error along the viewing ray over yaws and seeds. Very
// oblique views (under 40 deg down) are not held to it: there the silhouette centre
// overshoots by 3-6 cm (see README, "Known limits"). Both are measured without the colour
// fit (geometry.colorFitMaxShiftM), which moves the centre after them; with it, the error
// must be as small either way.
double meanErrorAlongRay(float cameraHeight, float pitch, bool silhouette, int* confirmed, bool colorFit = false) {
  double sumAlong = 0;
  *confirmed = 0;
  for (int k = 0; k < 8; ++k) {
    SynthBox box = brickOf(1, 0.6f, -1.4f + 0.4f * static_cast<float>(k));
    SynthScene scene = sceneWithBrick(cameraHeight, pitch, box);
    scene.seed = static_cast<std::uint64_t>(300 + k);
    Config cfg = Config::defaults();
    if (!silhouette) cfg.geometry.silhouetteNoiseRatio = 1000;
    if (!colorFit) cfg.geometry.colorFitMaxShiftM = 0;
    const RoiRun run = runScene(scene, 0, -1, true, cfg);
    if (run.outcome != RoiOutcome::Confirmed || run.detections.size() != 1) continue;
    ++*confirmed;
    const Point3f t = scene.topCenter(0);
    const float r = std::sqrt(t.x * t.x + t.y * t.y + t.z * t.z);
    const float* c = run.detections[0].centerM;
    sumAlong += static_cast<double>(((c[0] - t.x) * t.x + (c[1] - t.y) * t.y + (c[2] - t.z) * t.z) / r);
  }
  return *confirmed > 0 ? sumAlong / *confirmed : 0.0;
}

TEST(GeometryStage, FarCentreHasNoRangeBias) {
  const struct {
    float height, pitch;
  } views[] = {{5.0f, 1.0f}, {5.5f, 1.2f}, {6.0f, 1.3f}, {6.5f, 1.4f}, {4.5f, 0.9f}, {6.0f, 1.1f}};
  double sumWith = 0, sumWithout = 0;
  for (const auto& v : views) {
    int on = 0, off = 0;
    const double withSilhouette = meanErrorAlongRay(v.height, v.pitch, true, &on);
    const double without = meanErrorAlongRay(v.height, v.pitch, false, &off);
    std::printf("[ far bias ] camera %.1f m, pitch %.1f: along-ray error %+.4f m (outline centre: %+.4f m)\n",
                static_cast<double>(v.height), static_cast<double>(v.pitch), withSilhouette, without);
    ASSERT_GE(on, 6);
    ASSERT_GE(off, 6);
    EXPECT_LT(std::fabs(withSilhouette), 0.03);
    // The scene does exercise the drift the silhouette removes.
    EXPECT_LT(without, -0.02);
    sumWith += std::fabs(withSilhouette);
    sumWithout += std::fabs(without);
    // The colour fit, after either centre.
    for (bool silhouette : {true, false}) {
      int fitted = 0;
      const double withFit = meanErrorAlongRay(v.height, v.pitch, silhouette, &fitted, true);
      std::printf("[ far bias ]   colour fit after the %s centre: %+.4f m\n", silhouette ? "silhouette" : "outline",
                  withFit);
      ASSERT_GE(fitted, 6);
      EXPECT_LT(std::fabs(withFit), 0.015);
    }
  }
  // Over all views the drift is at most half the outline centre's (measured: 0.37 of it).
  EXPECT_LT(sumWith, sumWithout / 2);
}

// Beyond geometry.maxConfirmRangeM (6.5 m) a top is left unconfirmed and counted; the same
// bricks are confirmed when the limit is lifted, so it is the range that stops them.
TEST(GeometryStage, TopsBeyondTheConfirmRangeAreNotConfirmed) {
  int confirmedWithout = 0, rejectedWith = 0;
  for (int k = 0; k < 6; ++k) {
    const SynthBox box = brickOf(2, 1.2f, -1.2f + 0.5f * static_cast<float>(k));
    SynthScene scene = sceneWithBrick(6.0f, 1.0f, box);  // about 7.1 m range
    scene.seed = static_cast<std::uint64_t>(500 + k);
    Config lifted = Config::defaults();
    lifted.geometry.maxConfirmRangeM = 100;
    confirmedWithout += runScene(scene, 0, -1, true, lifted).outcome == RoiOutcome::Confirmed;
    const RoiRun run = runScene(scene, 0, -1, true);
    EXPECT_NE(run.outcome, RoiOutcome::Confirmed) << "yaw " << box.yawRad;
    EXPECT_TRUE(run.detections.empty());
    rejectedWith += run.stats.get(Counter::RejectedRange) > 0;
  }
  EXPECT_GE(confirmedWithout, 3);
  EXPECT_GE(rejectedWith, confirmedWithout);
}

// An ROI whose every point lies beyond the confirm range is left a region before any
// ground or cluster work (step 4b): nothing could pass, as a cluster's range is at least
// its mean depth. With the limit lifted the same boxes are clustered and confirmed, so it is
// the range that holds them back; a view within the range is not held back.
TEST(GeometryStage, RoisWhollyBeyondTheConfirmRangeSkipTheClusters) {
  int confirmedWithout = 0;
  for (int k = 0; k < 6; ++k) {
    const SynthBox box = brickOf(2, 1.2f, -1.2f + 0.5f * static_cast<float>(k));
    SynthScene scene = sceneWithBrick(7.3f, 1.25f, box);  // about 7.7 m range, every point beyond 6.5 m
    scene.seed = static_cast<std::uint64_t>(700 + k);
    Config lifted = Config::defaults();
    lifted.geometry.maxConfirmRangeM = 100;
    const RoiRun free = runScene(scene, 0, -1, true, lifted);
    confirmedWithout += free.outcome == RoiOutcome::Confirmed;
    EXPECT_EQ(free.stats.get(Counter::FarRois), 0u);
    const RoiRun run = runScene(scene, 0, -1, true);
    EXPECT_EQ(run.outcome, RoiOutcome::Rejected) << "yaw " << box.yawRad;
    EXPECT_TRUE(run.detections.empty());
    EXPECT_EQ(run.stats.get(Counter::FarRois), 1u) << "yaw " << box.yawRad;
    EXPECT_EQ(run.stats.get(Counter::Clusters), 0u) << "no cluster is examined";
    EXPECT_GT(run.stats.get(Counter::PointsUsed), 0u) << "the points were seen";
  }
  EXPECT_GE(confirmedWithout, 3);
  // Nearer (4.2 m range) the same test does not fire.
  const RoiRun run = runScene(sceneWithBrick(3.5f, 1.0f, brickOf(2, 1.2f, 0)), 0, -1, true);
  EXPECT_EQ(run.stats.get(Counter::FarRois), 0u);
  EXPECT_EQ(run.outcome, RoiOutcome::Confirmed);
}

// The lowest and highest image row of box i's top face, and the lowest of the whole box.
void topRows(const SynthScene& scene, std::size_t i, float* topMinV, float* topMaxV, float* boxMaxV) {
  const SynthBox& k = scene.boxes[i];
  const float c = std::cos(k.yawRad), s = std::sin(k.yawRad);
  *topMinV = 1e9f;
  *topMaxV = *boxMaxV = -1e9f;
  for (int corner = 0; corner < 8; ++corner) {
    const float la = ((corner & 1) ? 0.5f : -0.5f) * k.lengthM, lb = ((corner & 2) ? 0.5f : -0.5f) * k.widthM;
    const bool top = (corner & 4) != 0;
    const Point3f p = scene.at(k.a + c * la - s * lb, k.b + s * la + c * lb, k.baseM + (top ? k.heightM : 0.0f));
    const Eigen::Vector3f pc = transformPoint(scene.calib.depthToColor, Eigen::Vector3f(p.x, p.y, p.z));
    const float v = projectPoint(scene.calib.color, pc).y();
    if (top) {
      *topMinV = std::min(*topMinV, v);
      *topMaxV = std::max(*topMaxV, v);
    }
    *boxMaxV = std::max(*boxMaxV, v);
  }
}

// Step 10a at the image's border. A whole top whose near edge comes within a grid cell of the
// image's bottom (beyond the 2 px margin), its side face running out of the image, is
// confirmed: cells beyond the image beside a few noise-lifted side-face points do not make it
// partial (with them counted as the colour box's border, none of these is confirmed). A top
// cut by the bottom border stays partial; a whole one as near the top border is confirmed.
TEST(GeometryStage, ATopNearTheImageBottomIsWholeAndOneCutThereIsNot) {
  int near = 0, nearConfirmed = 0, cut = 0, cutConfirmed = 0, atTop = 0, atTopConfirmed = 0;
  const int height = test::d435Calibration().color.height;
  for (int k = 0; k < 400 && (near < 8 || cut < 8 || atTop < 8); ++k) {
    SynthBox red;
    red.yawRad = 0.3f + 0.2f * static_cast<float>(k % 5);
    SynthScene scene = sceneWithBrick(2.5f, 0.55f, red);
    scene.boxes[0].a = -0.6f + 0.3f * static_cast<float>(k % 5);
    scene.boxes[0].b = 1.7f + 0.004f * static_cast<float>(k / 5);
    scene.seed = static_cast<std::uint64_t>(900 + k);
    float topMinV = 0, topMaxV = 0, boxMaxV = 0;
    topRows(scene, 0, &topMinV, &topMaxV, &boxMaxV);
    const bool whole = topMaxV > static_cast<float>(height) - 6.0f && topMaxV < static_cast<float>(height) - 3.5f &&
                       boxMaxV > static_cast<float>(height) + 2.0f;
    const bool isCut = topMaxV > static_cast<float>(height) + 8.0f && topMinV < static_cast<float>(height) - 30.0f;
    if ((whole && near < 8) || (isCut && cut < 8)) {
      const RoiRun run = runScene(scene, 0, -1, true);
      const bool confirmed = run.outcome == RoiOutcome::Confirmed && !run.detections.empty();
      if (whole) {
        ++near;
        nearConfirmed += confirmed ? 1 : 0;
        if (confirmed) {
          EXPECT_LT(distance(run.detections[0].centerM, scene.topCenter(0)), 0.03f);
        }
      } else {
        ++cut;
        cutConfirmed += confirmed ? 1 : 0;
        EXPECT_GT(run.stats.get(Counter::RejectedPartial), 0u);
      }
    }
    // The same brick at the image's top, its far edge as near the border: no side face lies
    // beyond that edge, and the top is whole.
    SynthScene high = sceneWithBrick(2.0f, 0.8f, red);
    high.boxes[0].a = scene.boxes[0].a;
    high.boxes[0].b = 3.78f + 0.002f * static_cast<float>(k / 5);
    high.seed = scene.seed;
    topRows(high, 0, &topMinV, &topMaxV, &boxMaxV);
    if (atTop < 8 && topMinV > 3.5f && topMinV < 6.0f) {
      ++atTop;
      const RoiRun run = runScene(high, 0, -1, true);
      atTopConfirmed += run.outcome == RoiOutcome::Confirmed ? 1 : 0;
    }
  }
  std::printf("[ image border ] near the bottom %d/%d confirmed, cut there %d/%d, near the top %d/%d\n",
              nearConfirmed, near, cutConfirmed, cut, atTopConfirmed, atTop);
  ASSERT_GE(near, 6);
  ASSERT_GE(cut, 6);
  ASSERT_GE(atTop, 6);
  EXPECT_GE(nearConfirmed, near - 1);
  EXPECT_EQ(cutConfirmed, 0);
  EXPECT_GE(atTopConfirmed, atTop - 1);
}

// Clusters too small to be tested (specks of the class's colour at a top's height, which noise
// leaves around far tops) do not count against capacities.maxClusters: with room for two
// clusters, a brick behind three specks (numbered before it, nearer the image's top) is
// still tested and confirmed, and no cluster is counted as dropped.
TEST(GeometryStage, SpecksDoNotTakeTheClusterCapacity) {
  SynthBox red;
  SynthScene scene = sceneWithBrick(1.5f, 0.9f, red);
  scene.seed = 31;
  int roi[4];
  scene.colorRoi(0, roi);
  for (int k = 0; k < 3; ++k) {
    SynthBox speck;
    speck.lengthM = speck.widthM = speck.heightM = 0.02f;
    speck.baseM = 0.18f;  // at the brick's top height
    speck.a = scene.boxes[0].a - 0.1f + 0.1f * static_cast<float>(k);
    speck.b = scene.boxes[0].b + 0.17f;  // beyond the brick's far edge, 6 cm from it
    scene.boxes.push_back(speck);
  }
  Config tight = Config::defaults();
  tight.capacities.maxClusters = 2;
  const RoiRun run = runRoi(scene, 0, roi, true, tight);
  EXPECT_EQ(run.outcome, RoiOutcome::Confirmed);
  ASSERT_EQ(run.detections.size(), 1u);
  EXPECT_LT(distance(run.detections[0].centerM, scene.topCenter(0)), 0.02f);
  EXPECT_EQ(run.stats.get(Counter::DroppedClusters), 0u);
  // The specks are there: with room for one cluster fewer than the brick needs, it is lost
  // and counted.
  Config one = tight;
  one.capacities.maxClusters = 1;
  SynthScene two = scene;
  SynthBox second = scene.boxes[0];
  second.a += 0.5f;
  two.boxes.push_back(second);
  int both[4];
  unionRoi(two, 0, 4, both);
  const RoiRun capped = runRoi(two, 0, both, true, one);
  EXPECT_EQ(capped.detections.size(), 1u);
  EXPECT_EQ(capped.stats.get(Counter::DroppedClusters), 1u);
}

// A colour box too small to hold its class's top face at the depth seen through it is
// dropped before any plane or cluster work (step 1b): a speck in the middle of a red top at
// 1.2 m is counted as too small, while the brick's own box, over a spread of distances
// (1-6 m range) and yaws, is never held back by that test and is still confirmed.
TEST(GeometryStage, SmallBoxesForTheirDepthSkipTheGeometry) {
  SynthBox red;
  red.yawRad = 0.3f;
  const SynthScene near = sceneWithBrick(1.2f, 1.2f, red);
  int full[4];
  near.colorRoi(0, full);
  const int cx = (full[0] + full[2]) / 2, cy = (full[1] + full[3]) / 2;
  const int speck[4] = {cx - 8, cy - 8, cx + 8, cy + 8};
  const RoiRun held = runRoi(near, 0, speck);
  EXPECT_EQ(held.outcome, RoiOutcome::TooSmall);
  EXPECT_EQ(held.stats.get(Counter::TooSmallForDepth), 1u);
  EXPECT_EQ(held.stats.get(Counter::PointsUsed), 0u) << "no points are collected for a box held back";
  EXPECT_TRUE(held.detections.empty());

  int confirmed = 0, views = 0;
  for (int k = 0; k < 10; ++k) {
    const bool isRed = k % 2 == 0;
    SynthBox box = brickOf(isRed ? 0 : 1, isRed ? 0.3f : 0.6f, -1.4f + 0.3f * static_cast<float>(k));
    SynthScene scene = sceneWithBrick(0.9f + 0.5f * static_cast<float>(k), 0.7f + 0.07f * static_cast<float>(k), box);
    scene.seed = static_cast<std::uint64_t>(700 + k);
    if (!fullyInColour(scene, 0)) continue;
    ++views;
    const RoiRun run = runScene(scene, 0);
    EXPECT_NE(run.outcome, RoiOutcome::TooSmall) << "view " << k;
    EXPECT_EQ(run.stats.get(Counter::TooSmallForDepth), 0u) << "view " << k;
    confirmed += run.outcome == RoiOutcome::Confirmed;
    // The bound holds for the brick's exact outline too (no enlargement, no margin).
    int tight[4];
    scene.colorRoi(0, tight, 0.0f, 0);
    EXPECT_NE(runRoi(scene, box.classId, tight).outcome, RoiOutcome::TooSmall) << "tight box, view " << k;
  }
  EXPECT_GE(views, 8);
  EXPECT_GE(confirmed, views - 2);  // measured: 8 of 9 (the gate never fires on them)
}

// The ROI's depth box is narrowed to the depths seen through the colour box (step 1b):
// at 2 m it is at least 10 % narrower than the box for every depth in range (measured: 172 ->
// 138 columns), and the top is still confirmed where it is.
TEST(GeometryStage, DepthBoxIsNarrowedToTheDepthsSeen) {
  SynthBox red;
  red.yawRad = 0.4f;
  const SynthScene scene = sceneWithBrick(1.5f, 0.9f, red);
  const RoiRun run = runScene(scene, 0);
  ASSERT_EQ(run.outcome, RoiOutcome::Confirmed) << roiOutcomeName(run.outcome);
  EXPECT_LT(distance(run.detections[0].centerM, scene.topCenter(0)), 0.02f);
  DepthRegistration reg;
  reg.configure(scene.calib);
  int roi[4];
  scene.colorRoi(0, roi);
  const Config config = Config::defaults();
  const PixelBox wide = reg.colorRoiToDepthBox(roi, 0.5f * config.geometry.minDepthM, config.geometry.maxDepthM);
  const PixelBox& used = run.debug.depthBox;
  EXPECT_GE(used.x0, wide.x0);
  EXPECT_LE(used.x1, wide.x1);
  EXPECT_LT(10 * (used.x1 - used.x0), 9 * (wide.x1 - wide.x0)) << "wide " << wide.x0 << ".." << wide.x1 << ", used "
                                                             << used.x0 << ".." << used.x1;
}

// A red brick stacked across one end of a blue one hides 0.25 m of the blue top: what is
// seen is 0.95 m long, within the size tolerance of 1.2 m (20% + 3 cm), but its centre is
// 12.5 cm off. A side may fall short by at most 2 x maxCentreShiftM plus one sigma, so it is
// not confirmed; uncovered, the same brick is.
TEST(GeometryStage, PartlyHiddenLongTopIsNotConfirmed) {
  int offCentre = 0;
  for (int k = 0; k < 3; ++k) {
    const SynthBox blue = brickOf(2, 1.2f, 0.1f + 0.2f * static_cast<float>(k));
    SynthScene open = sceneWithBrick(2.0f, 1.0f, blue);
    open.seed = static_cast<std::uint64_t>(40 + k);
    SynthScene covered = open;
    SynthBox red;
    red.baseM = 0.2f;
    red.yawRad = blue.yawRad + 1.5707963f;
    red.a = blue.a + 0.45f * std::cos(blue.yawRad);
    red.b = covered.boxes[0].b + 0.45f * std::sin(blue.yawRad);
    covered.boxes.push_back(red);
    ASSERT_TRUE(fullyInColour(open, 0));
    const RoiRun seen = runScene(open, 0, -1, true);
    ASSERT_EQ(seen.outcome, RoiOutcome::Confirmed) << "yaw " << blue.yawRad;
    const RoiRun hidden = runScene(covered, 0, -1, true);
    for (const Detection& d : hidden.detections)
      EXPECT_LT(distance(d.centerM, covered.topCenter(0)), 0.05f) << "yaw " << blue.yawRad << " length " << d.sizeM[0];
    // Without the limit the relative tolerance alone passes it, off by more than 10 cm.
    Config loose = Config::defaults();
    loose.geometry.maxCentreShiftM = 10;
    for (const Detection& d : runScene(covered, 0, -1, true, loose).detections)
      offCentre += distance(d.centerM, covered.topCenter(0)) > 0.1f;
  }
  EXPECT_GE(offCentre, 2);
}

// A brick stacked on a brick of its colour, 3.5-4.5 m away: the band of the second level
// (0.4 m minus the tolerance and 2.5 sigma, about 0.2 m there) also holds both bricks'
// upper side faces and the base's, and the cluster's median falls to about 0.33 m, below
// the level's limit. The top's own points (the inner half of its rectangle) still sit at
// 0.4 m, and they confirm it (with the cluster's median alone, 2 of these 6 were).
TEST(GeometryStage, StackOfOneColourIsConfirmedByItsTopsOwnPoints) {
  int confirmed = 0, runs = 0;
  for (int k = 0; k < 6; ++k) {
    SynthBox base = brickOf(3, 1.8f, -0.9f + 0.35f * static_cast<float>(k));
    SynthBox top = base;
    top.baseM = 0.2f;
    const float height = 2.6f + 0.2f * static_cast<float>(k % 3);
    SynthScene scene = sceneWithBrick(height, 0.75f, base);
    top.b = scene.boxes[0].b;
    scene.boxes.push_back(top);
    scene.seed = static_cast<std::uint64_t>(70 + k);
    if (!fullyInColour(scene, 1)) continue;
    ++runs;
    const RoiRun run = runScene(scene, 1, -1, true);
    for (const Detection& d : run.detections) {
      if (distance(d.centerM, scene.topCenter(1)) < 0.1f) {
        ++confirmed;
        EXPECT_NEAR(d.heightM, 0.33f, 0.06f) << "the cluster's median, yaw " << base.yawRad;
      }
    }
  }
  ASSERT_GE(runs, 4);
  EXPECT_GE(confirmed, runs - 1);
}

// 4.5-5.5 m away, depth noise (2.5 sigma is 0.2-0.3 m) blurs two bricks of one colour side
// by side into one outline whose width is no longer a clean multiple of the brick's, and
// the depth cut (step 10c') gives up. The colour mask still shows them: the class's box is
// posed on either half (step 10c''), both fits hold the class and together explain the
// mask, and both bricks are confirmed. Without the colour fit, fewer are. A single box of
// another size (0.45 x 0.3 m, red) is not taken for two red bricks.
TEST(GeometryStage, FarTouchingBricksOfOneColourAreToldApartByColour) {
  int found = 0, foundWithoutColour = 0, pairs = 0;
  for (int k = 0; k < 6; ++k) {
    const int classId = 1 + k % 3;
    const float length = classId == 1 ? 0.6f : (classId == 2 ? 1.2f : 1.8f);
    SynthScene scene;
    scene.cameraHeightM = 3.2f + 0.2f * static_cast<float>(k % 2);
    scene.pitchRad = 0.7f;
    scene.seed = static_cast<std::uint64_t>(500 + k);
    const float yaw = -0.6f + 0.25f * static_cast<float>(k);
    SynthBox left, right;
    left.classId = right.classId = classId;
    left.lengthM = right.lengthM = length;
    left.yawRad = right.yawRad = yaw;
    const float c = std::cos(yaw), s = std::sin(yaw), off = 0.5f * (0.20f + 0.002f);
    left.a = s * off;
    left.b = scene.axisB() - c * off;
    right.a = -s * off;
    right.b = scene.axisB() + c * off;
    scene.boxes = {left, right};
    if (!fullyInColour(scene, 0) || !fullyInColour(scene, 1)) continue;
    ++pairs;
    int both[4];
    unionRoi(scene, 0, 1, both);
    Config noColour = Config::defaults();
    noColour.geometry.colorFitMaxShiftM = 0;
    for (int pass = 0; pass < 2; ++pass) {
      const RoiRun run = runRoi(scene, classId, both, true, pass == 0 ? Config::defaults() : noColour);
      for (std::size_t i = 0; i < 2; ++i) {
        bool hit = false;
        for (const Detection& d : run.detections) {
          if (distance(d.centerM, scene.topCenter(i)) < 0.05f) hit = true;
        }
        (pass == 0 ? found : foundWithoutColour) += hit ? 1 : 0;
      }
      if (pass == 0) {
        EXPECT_LE(run.detections.size(), 2u) << "class " << classId << " yaw " << yaw;
      }
    }
  }
  ASSERT_GE(pairs, 4);
  EXPECT_GE(found, 2 * pairs - 1);
  EXPECT_LT(foundWithoutColour, found);
  std::printf("[ far pairs ] %d pairs: %d bricks found, %d without the colour fit\n", pairs, found, foundWithoutColour);
  // One red box of 0.45 x 0.3 m, as tall as a brick, at the same ranges.
  for (int k = 0; k < 4; ++k) {
    SynthBox box;
    box.classId = 0;
    box.lengthM = 0.45f;
    box.widthM = 0.30f;
    box.yawRad = -0.5f + 0.3f * static_cast<float>(k);
    SynthScene scene = sceneWithBrick(3.2f + 0.2f * static_cast<float>(k % 2), 0.7f, box);
    scene.seed = static_cast<std::uint64_t>(600 + k);
    const RoiRun run = runScene(scene, 0, -1, true);
    EXPECT_TRUE(run.detections.empty()) << "yaw " << box.yawRad << ": " << run.detections.size() << " detections";
  }
}

// The generator's low red box, 0.45 x 0.3 x 0.12 m, at `yaw`.
SynthBox lowRedBox(float yaw) {
  SynthBox box;
  box.classId = 0;
  box.lengthM = 0.45f;
  box.widthM = 0.30f;
  box.heightM = 0.12f;
  box.yawRad = yaw;
  return box;
}

// A red box lower and larger than a brick (0.45 x 0.3 x 0.12 m, one of the generator's
// wrong-size boxes) 3.6-5 m away. There the band of a first-level top is cut at half a brick
// only and the noise is near that, so the box's upper points pass as a brick's top and its
// noisy outline as a brick's (3 detections in these 10 views without step 10b''). The
// points over the inner half of the colour fit, cut only well below, have the box's own
// height. (From about 5.3 m on, where a point's noise exceeds the 8 cm the box is lower by,
// such a box may still pass.)
TEST(GeometryStage, AFarLowBoxIsNotABrick) {
  int detections = 0, placed = 0;
  for (int k = 0; k < 10; ++k) {
    SynthScene scene = sceneWithBrick(2.2f + 0.1f * static_cast<float>(k), 0.65f,
                                      lowRedBox(-0.7f + 0.13f * static_cast<float>(k)));
    scene.seed = static_cast<std::uint64_t>(700 + k);
    if (!fullyInColour(scene, 0)) continue;
    ++placed;
    const RoiRun run = runScene(scene, 0, -1, true);
    detections += static_cast<int>(run.detections.size());
  }
  ASSERT_GE(placed, 6);
  EXPECT_EQ(detections, 0) << "of " << placed << " boxes";
}

// A 0.4 m cube of a brick's colour 5-6 m away: its top lies at the second level and is two
// brick widths wide, and within the noise there as long as a green brick (or a red one),
// so it was cut into two brick-wide strips and one or both passed (`hard`: three false
// positives; 2 of these 8 views with the cut). At that range a second level's noise band
// spans a brick's height and takes in the level below: no strips are cut there.
TEST(GeometryStage, AFarCubeAtTheSecondLevelIsNotCutIntoBricks) {
  int detections = 0, placed = 0, split = 0;
  for (int k = 0; k < 8; ++k) {
    SynthBox cube;
    cube.lengthM = cube.widthM = cube.heightM = 0.4f;
    cube.yawRad = 0.1f * static_cast<float>(k % 4);
    cube.classId = k < 4 ? 1 : 0;
    SynthScene scene = sceneWithBrick(4.5f + 0.05f * static_cast<float>(k), 0.95f, cube);
    scene.seed = static_cast<std::uint64_t>(1400 + k);
    if (!fullyInColour(scene, 0)) continue;
    ++placed;
    const RoiRun run = runScene(scene, 0, -1, true);
    detections += static_cast<int>(run.detections.size());
    split += static_cast<int>(run.stats.get(Counter::SplitClusters));
  }
  ASSERT_GE(placed, 6);
  EXPECT_EQ(detections, 0) << "of " << placed << " cubes";
  std::printf("[ far cube ] %d cubes: %d detections, %d clusters split\n", placed, detections, split);
}

// A long brick (orange, blue) 4.5-5.5 m away, seen obliquely: the noise band takes in the
// upper part of its long side face and the outline comes out too wide for a brick (0.37-0.41
// m for 0.2 in `hard`). Its colour fit holds the class and the band around it does not
// (step 10c'''), so it is confirmed as one brick (8 of these 8 views; 4 without that step,
// 2 without any colour fit).
TEST(GeometryStage, AFarLongBrickTooWideInDepthIsOneBrickByColour) {
  int found = 0, foundWithoutColour = 0, placed = 0;
  Config noColour = Config::defaults();
  noColour.geometry.colorFitMaxShiftM = 0;
  for (int k = 0; k < 8; ++k) {
    const bool orange = k % 2 == 0;
    SynthBox brick = brickOf(orange ? 3 : 2, orange ? 1.8f : 1.2f, -0.5f + 0.15f * static_cast<float>(k));
    SynthScene scene = sceneWithBrick(2.9f + 0.1f * static_cast<float>(k), 0.6f, brick);
    scene.seed = static_cast<std::uint64_t>(800 + k);
    if (!fullyInColour(scene, 0)) continue;
    ++placed;
    for (int pass = 0; pass < 2; ++pass) {
      const RoiRun run = runScene(scene, 0, -1, true, pass == 0 ? Config::defaults() : noColour);
      for (const Detection& d : run.detections) {
        if (distance(d.centerM, scene.topCenter(0)) < 0.05f) ++(pass == 0 ? found : foundWithoutColour);
      }
      if (pass == 0) {
        EXPECT_LE(run.detections.size(), 1u) << "k " << k;
      }
    }
  }
  ASSERT_GE(placed, 6);
  EXPECT_GE(found, placed - 1);
  EXPECT_GT(found, foundWithoutColour);
  std::printf("[ far long ] %d bricks: %d found, %d without the colour\n", placed, found, foundWithoutColour);
}

// A brick on ground that reads as its own class (sand labelled orange under a warm white
// balance, grass labelled green): the colour fit has nothing to hold it, as its band is the
// class too, and would wander within its reach (the synthetic `medium` set with red x 1.15
// and blue x 0.85 had 4 orange tops placed 21-28 cm off). Such a fit is not used: the top
// keeps its depth outline, and every top is found as near as with no colour fit at all.
TEST(GeometryStage, AColourFitOnGroundOfTheClassIsNotUsed) {
  Config noColour = Config::defaults();
  noColour.geometry.colorFitMaxShiftM = 0;
  int placed = 0, near = 0, nearWithoutColour = 0;
  for (int k = 0; k < 6; ++k) {
    const bool orange = k % 2 == 0;
    SynthBox brick = brickOf(orange ? 3 : 1, orange ? 1.8f : 0.6f, -0.6f + 0.25f * static_cast<float>(k));
    SynthScene scene = sceneWithBrick(2.2f + 0.15f * static_cast<float>(k), 0.75f, brick);
    scene.seed = static_cast<std::uint64_t>(1200 + k);
    if (!fullyInColour(scene, 0)) continue;
    ++placed;
    const auto label = static_cast<std::uint8_t>(brick.classId + 1);
    int roi[4];
    scene.colorRoi(0, roi);
    for (int pass = 0; pass < 2; ++pass) {
      const RoiRun run = runRoi(scene, brick.classId, roi, true, pass == 0 ? Config::defaults() : noColour, label);
      float best = 1e9f;
      for (const Detection& d : run.detections) best = std::min(best, distance(d.centerM, scene.topCenter(0)));
      if (best < 0.06f) ++(pass == 0 ? near : nearWithoutColour);
      if (pass == 0) {
        EXPECT_LE(run.detections.size(), 1u) << "k " << k;
        for (int c = 0; c < run.debug.clustersTested && c < RoiDebug::kMaxClusters; ++c)
          EXPECT_EQ(run.debug.colorFit[c].inside, 0) << "a colour fit was used, k " << k;
      }
    }
  }
  ASSERT_GE(placed, 5);
  EXPECT_GE(nearWithoutColour, placed - 1);
  EXPECT_EQ(near, nearWithoutColour);
  std::printf("[ class ground ] %d bricks: %d within 6 cm (%d with no colour fit)\n", placed, near, nearWithoutColour);
}

// Step 10i's bands (and its far ring's cap) are pixel widths tuned at 640x360; they cover an
// angle, so at 1280x720 (fx 908 px) they are twice as wide. A brick's colour comes with a rim
// of blur about one pixel wide at 640x360 and two at 1280x720: with 3-pixel bands at both
// sizes, that rim alone filled most of the band and whole tops were dropped (`hard` with its
// colour upscaled to 1280x720 lost 4 of 84 bricks, all this way).
TEST(GeometryStage, TopsAtTwiceTheColourResolutionAreConfirmedAsAtTheDefault) {
  int placed = 0, found[2] = {0, 0}, spill[2] = {0, 0};
  for (int k = 0; k < 8; ++k) {
    const int classId = k % 4;
    const float length = classId == 0 ? 0.3f : (classId == 1 ? 0.6f : (classId == 2 ? 1.2f : 1.8f));
    SynthScene scene = sceneWithBrick(2.2f + 0.1f * static_cast<float>(k), 0.75f,
                                      brickOf(classId, length, -0.7f + 0.2f * static_cast<float>(k)));
    scene.seed = static_cast<std::uint64_t>(1700 + k);
    if (!fullyInColour(scene, 0)) continue;
    ++placed;
    for (int scale = 1; scale <= 2; ++scale) {
      SynthScene s = scene;
      Intrinsics& c = s.calib.color;
      c.width *= scale;
      c.height *= scale;
      c.fx *= scale;
      c.fy *= scale;
      c.ppx = (c.ppx + 0.5) * scale - 0.5;
      c.ppy = (c.ppy + 0.5) * scale - 0.5;
      int roi[4];
      s.colorRoi(0, roi);
      const RoiRun run = runRoi(s, classId, roi, true, Config::defaults(), 0, scale - 1);
      for (const Detection& d : run.detections) found[scale - 1] += distance(d.centerM, s.topCenter(0)) < 0.05f ? 1 : 0;
      spill[scale - 1] += static_cast<int>(run.stats.get(Counter::RejectedSpill));
    }
  }
  ASSERT_GE(placed, 6);
  EXPECT_GE(found[0], placed - 1);
  EXPECT_GE(found[1], found[0]);
  EXPECT_EQ(spill[1], 0);
  std::printf("[ 1280x720 ] %d bricks: %d found at 640x360 (%d dropped by the spill), %d at 1280x720 (%d)\n", placed,
              found[0], spill[0], found[1], spill[1]);
}

// Step 10i: two red bricks side by side make a 0.4 x 0.3 m block of their colour, which far
// away passed as one red top at their seam (6-9 cm from either brick: `far` and `hard`).
// Around such a top the colour runs on where no other top explains it, so it is not
// confirmed: every top put out here is one of the two bricks.
TEST(GeometryStage, TwoRedBricksSideBySideAreNotOneTopAtTheirSeam) {
  int placed = 0, found = 0, seam = 0, spill = 0;
  for (int k = 0; k < 8; ++k) {
    SynthBox red;
    red.yawRad = -0.8f + 0.2f * static_cast<float>(k);
    const SynthScene scene = sceneWithPair(2.9f + 0.06f * static_cast<float>(k), 0.6f, red, 0.0f, 0.2f,
                                           static_cast<std::uint64_t>(1500 + k));
    if (!fullyInColour(scene, 0) || !fullyInColour(scene, 1)) continue;
    ++placed;
    const RoiRun run = runPair(scene);
    for (const Detection& d : run.detections) {
      const float e = std::min(distance(d.centerM, scene.topCenter(0)), distance(d.centerM, scene.topCenter(1)));
      found += e < 0.05f ? 1 : 0;
      seam += e < 0.05f ? 0 : 1;
    }
    spill += static_cast<int>(run.stats.get(Counter::RejectedSpill));
  }
  ASSERT_GE(placed, 6);
  EXPECT_EQ(seam, 0);
  std::printf("[ red pair ] %d pairs at 5-6 m: %d tops found, %d elsewhere, %d rejected by the spill\n", placed, found,
              seam, spill);
}

// Step 10c': two long bricks side by side, shifted along each other, come as one cluster
// about two widths across. Its measured width carries the grid spacing and the quantiles'
// noise (0.444 m for two oranges at 2.6 m in `hard`), and the cut must allow for that.
TEST(GeometryStage, TwoShiftedBricksSideBySideAreCutIntoBoth) {
  int placed = 0, found = 0;
  for (int k = 0; k < 6; ++k) {
    SynthBox orange = brickOf(3, 1.8f, -0.4f + 0.15f * static_cast<float>(k));
    const SynthScene scene = sceneWithPair(1.9f + 0.05f * static_cast<float>(k), 0.85f, orange,
                                           0.3f + 0.05f * static_cast<float>(k), 0.2f,
                                           static_cast<std::uint64_t>(1600 + k));
    if (!fullyInColour(scene, 0) || !fullyInColour(scene, 1)) continue;
    ++placed;
    const RoiRun run = runPair(scene);
    for (std::size_t b = 0; b < 2; ++b) {
      bool near = false;
      for (const Detection& d : run.detections) near = near || distance(d.centerM, scene.topCenter(b)) < 0.05f;
      found += near ? 1 : 0;
    }
  }
  ASSERT_GE(placed, 4);
  EXPECT_GE(found, 2 * placed - 1);
  std::printf("[ shifted pair ] %d pairs: %d of %d tops found\n", placed, found, 2 * placed);
}

// A brick stacked on one of its colour, seen from the side: the upper part of the lower
// brick's side face lies in the first level's band and joins the top's cluster. Its median
// is still the second level's, but a plane through all its points leaned towards that
// vertical strip (57-84 degrees in the synthetic `medium` set: three such tops taken as
// tilted). The tilt is fitted to the points near the top's height only (step 10d): all 6
// upper tops found here, against 2 (4 taken as tilted) with every point in the fit.
TEST(GeometryStage, ABrickStackedOnOneOfItsColourIsNotTakenAsTilted) {
  int found = 0, placed = 0, tilted = 0;
  for (int k = 0; k < 6; ++k) {
    SynthBox lower, upper;
    lower.classId = upper.classId = k % 2 == 0 ? 1 : 0;
    lower.lengthM = upper.lengthM = lower.classId == 1 ? 0.6f : 0.3f;
    lower.yawRad = upper.yawRad = -0.7f + 0.3f * static_cast<float>(k);
    upper.baseM = 0.2f;
    // Nearly nadir, the stack near the image's side: its side faces are in view.
    lower.a = k % 3 == 0 ? -0.8f : 0.8f;
    SynthScene scene = sceneWithBrick(2.3f + 0.05f * static_cast<float>(k), 1.45f, lower);
    upper.a = scene.boxes[0].a;
    upper.b = scene.boxes[0].b;
    scene.boxes.push_back(upper);
    scene.seed = static_cast<std::uint64_t>(1300 + k);
    if (!fullyInColour(scene, 0)) continue;
    ++placed;
    int roi[4];
    unionRoi(scene, 0, 1, roi);
    const RoiRun run = runRoi(scene, upper.classId, roi, true, Config::defaults());
    for (const Detection& d : run.detections) found += distance(d.centerM, scene.topCenter(1)) < 0.05f ? 1 : 0;
    tilted += static_cast<int>(run.stats.get(Counter::RejectedTilt));
  }
  ASSERT_GE(placed, 5);
  EXPECT_GE(found, placed - 1);
  EXPECT_EQ(tilted, 0);
  std::printf("[ stacked on its colour ] %d stacks: %d upper tops found, %d clusters taken as tilted\n", placed, found, tilted);
}

// A brick of class `classId` on the ground touching one of its class stacked beside it, on a
// base of class `baseClass` and length `baseLength` (on the far side), all three at `yaw`.
SynthScene twoLevelScene(float cameraHeight, float yaw, std::uint64_t seed, int classId, float length, int baseClass,
                         float baseLength) {
  SynthScene scene;
  scene.cameraHeightM = cameraHeight;
  scene.pitchRad = 0.75f;
  scene.seed = seed;
  const float c = std::cos(yaw), s = std::sin(yaw), off = 0.5f * (0.20f + 0.002f);
  SynthBox ground, stacked, base;
  ground.classId = stacked.classId = classId;
  ground.lengthM = stacked.lengthM = length;
  base.classId = baseClass;
  base.lengthM = baseLength;
  ground.yawRad = stacked.yawRad = base.yawRad = yaw;
  ground.a = s * off;
  ground.b = scene.axisB() - c * off;
  stacked.a = base.a = -s * off;
  stacked.b = base.b = scene.axisB() + c * off;
  stacked.baseM = 0.2f;
  scene.boxes = {ground, stacked, base};
  return scene;
}

// How many of the tops of boxes 0 and 1 some detection lies within `tolerance` of; every
// detection must lie that near one of them.
int topsFound(const RoiRun& run, const SynthScene& scene, float tolerance, const char* what) {
  bool hit[2] = {false, false};
  for (const Detection& d : run.detections) {
    const float d0 = distance(d.centerM, scene.topCenter(0)), d1 = distance(d.centerM, scene.topCenter(1));
    EXPECT_LT(std::min(d0, d1), tolerance) << what << ": a detection away from both tops";
    hit[0] = hit[0] || d0 < tolerance;
    hit[1] = hit[1] || d1 < tolerance;
  }
  return (hit[0] ? 1 : 0) + (hit[1] ? 1 : 0);
}

// A brick on the ground touching one of its colour stacked beside it (on a base of another
// colour, on the far side): one cluster, because every height from the first level's band
// up is some level's band, with its median between the levels (none of these 12 tops was
// found). Its points split by their nearest level (step 10b''') give both tops in most
// views (10 of 12 with neighbourhood medians, 9 by each point's own height; a ground top
// whose level took in the lower half of its neighbour's side face may still be too wide).
TEST(GeometryStage, BricksOnTwoLevelsTouchingAreToldApartByLevel) {
  int found = 0, expected = 0;
  for (int k = 0; k < 6; ++k) {
    const float yaw = -0.5f + 0.2f * static_cast<float>(k);
    const SynthScene scene = twoLevelScene(2.2f + 0.1f * static_cast<float>(k % 4), yaw,
                                           static_cast<std::uint64_t>(900 + k), 2, 1.2f, 3, 1.8f);
    if (!fullyInColour(scene, 0) || !fullyInColour(scene, 1)) continue;
    expected += 2;
    int both[4];
    unionRoi(scene, 0, 1, both);
    // A top may come twice (the level's points were also cut into strips, and each strip's
    // colour fit found it); the detector merges such twins. None is elsewhere.
    found += topsFound(runRoi(scene, 2, both, true, Config::defaults()), scene, 0.05f, "two levels");
  }
  ASSERT_GE(expected, 8);
  EXPECT_GE(4 * found, 3 * expected);
  std::printf("[ two levels ] %d of %d tops found\n", found, expected);
}

// The same at 3.6-4.4 m with red bricks, the stacked one on a red base (as a red brick on
// the ground touching a red pair stacked beside it): there the noise is a quarter to two
// fifths of a brick (0.05-0.08 m a point), and a point's own height put it on the wrong
// level so often that the two modes of height were not seen. Each point's level is now that
// of the median height of its grid neighbourhood (step 10b'''), and a top split by level
// is moved by its colour fit by 5 cm at most (the red base below the stacked top is the
// class too): 14 of these 16 tops are found (2 by each point's own height), none elsewhere.
TEST(GeometryStage, FarBricksOnTwoLevelsOfOneColourAreToldApartByLevel) {
  int found = 0, expected = 0;
  for (int k = 0; k < 8; ++k) {
    const SynthScene scene = twoLevelScene(2.6f + 0.2f * static_cast<float>(k % 4), -0.7f + 0.2f * static_cast<float>(k),
                                           static_cast<std::uint64_t>(2300 + k), 0, 0.3f, 0, 0.3f);
    if (!fullyInColour(scene, 0) || !fullyInColour(scene, 1)) continue;
    expected += 2;
    int both[4];
    unionRoi(scene, 0, 1, both);
    found += topsFound(runRoi(scene, 0, both, true, Config::defaults()), scene, 0.1f, "far two levels");
  }
  ASSERT_GE(expected, 12);
  std::printf("[ far two levels ] %d of %d tops found\n", found, expected);
  EXPECT_GE(4 * found, 3 * expected);
}

// A red-coloured box whose top lies between the levels (0.3 m high, a red brick's top
// otherwise) at 3.5-5 m is no brick on either level: its cluster fails the height test, and
// its heights (each point's neighbourhood median, step 10b''') have one mode, halfway
// between, so the level split does not make two tops of it.
TEST(GeometryStage, AFarBoxTopBetweenTwoLevelsIsNotSplitByLevel) {
  int placed = 0, detections = 0;
  std::uint32_t heightRejected = 0, levelSplits = 0;
  for (int k = 0; k < 8; ++k) {
    SynthBox box = brickOf(0, 0.3f, -0.6f + 0.15f * static_cast<float>(k));
    box.heightM = 0.3f;
    SynthScene scene = sceneWithBrick(2.6f + 0.2f * static_cast<float>(k % 4), 0.75f + 0.05f * static_cast<float>(k % 3), box);
    scene.seed = static_cast<std::uint64_t>(2400 + k);
    if (!fullyInColour(scene, 0)) continue;
    ++placed;
    const RoiRun run = runScene(scene, 0, -1, true);
    detections += static_cast<int>(run.detections.size());
    heightRejected += run.stats.get(Counter::RejectedHeight);
    levelSplits += run.stats.get(Counter::LevelSplitClusters);
  }
  ASSERT_GE(placed, 6);
  EXPECT_GE(heightRejected, static_cast<std::uint32_t>(placed));
  EXPECT_EQ(levelSplits, 0u);
  EXPECT_EQ(detections, 0);
}

// Two red bricks side by side, touching, at 4.8-5.8 m: the noise-widened size tolerances took
// the pair (0.41-0.44 x 0.35-0.36 m in `hard`) as one top, which step 10i dropped because the
// other brick filled its band, so neither was found; and the pair's two colour fits, each
// scoring alike anywhere on the one-coloured mask, ended about 11 cm apart. A cluster whose
// fit as one brick leaves the class in its band is now tried as a pair, and a pair whose fits
// meet is fitted as one box twice a brick wide, its halves refined: 12 of these 16 bricks
// are found (none before), and none elsewhere.
TEST(GeometryStage, AFarRedPairSideBySideIsTwoBricks) {
  int placed = 0, found = 0;
  for (int k = 0; k < 8; ++k) {
    SynthBox brick = brickOf(0, 0.3f, -0.8f + 0.2f * static_cast<float>(k));
    SynthScene scene = sceneWithPair(3.3f + 0.2f * static_cast<float>(k % 4), 0.8f, brick, 0.02f * static_cast<float>(k % 3),
                                     0.202f, static_cast<std::uint64_t>(2700 + k));
    if (!fullyInColour(scene, 0) || !fullyInColour(scene, 1)) continue;
    ++placed;
    found += topsFound(runPair(scene), scene, 0.1f, "far red pair");
  }
  ASSERT_GE(placed, 6);
  std::printf("[ far red pair ] %d pairs: %d of %d bricks found\n", placed, found, 2 * placed);
  EXPECT_GE(found, placed);
}

// A red box 0.45 x 0.3 x 0.12 m at 4.4-5.6 m, where the noise hides that it is 8 cm lower than
// a brick, is as large as two red bricks side by side (0.4 x 0.3 m): the pair fitted as one
// box twice a brick wide (step 10c'') fits it too but leaves a little of it in its band, so
// that band must be nearly free of the class (kMaxDoubleSpill 0.1; at 0.2, 2 of these 10
// boxes came out as red pairs).
TEST(GeometryStage, AFarLowBoxIsNotAPairOfBricks) {
  int placed = 0, detections = 0;
  for (int k = 0; k < 10; ++k) {
    SynthScene scene = sceneWithBrick(3.2f + 0.2f * static_cast<float>(k % 4), 0.8f,
                                      lowRedBox(-0.9f + 0.2f * static_cast<float>(k)));
    scene.seed = static_cast<std::uint64_t>(2800 + k);
    if (!fullyInColour(scene, 0)) continue;
    ++placed;
    detections += static_cast<int>(runScene(scene, 0, -1, true).detections.size());
  }
  ASSERT_GE(placed, 8);
  EXPECT_EQ(detections, 0) << "of " << placed << " boxes";
}

// The lowest image row of box i's top face (its four upper corners), colour pixels.
float topFaceBottomRow(const SynthScene& scene, std::size_t i) {
  const SynthBox& k = scene.boxes[i];
  const float c = std::cos(k.yawRad), s = std::sin(k.yawRad);
  float bottom = -1e9f;
  for (int corner = 0; corner < 4; ++corner) {
    const float la = ((corner & 1) ? 0.5f : -0.5f) * k.lengthM, lb = ((corner & 2) ? 0.5f : -0.5f) * k.widthM;
    const Point3f p = scene.at(k.a + c * la - s * lb, k.b + s * la + c * lb, k.baseM + k.heightM);
    const Eigen::Vector3f pc = transformPoint(scene.calib.depthToColor, Eigen::Vector3f(p.x, p.y, p.z));
    bottom = std::max(bottom, projectPoint(scene.calib.color, pc).y());
  }
  return bottom;
}

// An oblique view of a brick near the bottom of the image: its top face is whole in the
// image, its near side face runs out of it. Only the points near the top's height decide
// whether a top is cut (step 10a), so it is confirmed.
TEST(GeometryStage, ATopIsWholeWhenOnlyItsSideLeavesTheImage) {
  int placed = 0, confirmed = 0;
  for (int k = 0; k < 4; ++k) {
    SynthBox orange = brickOf(3, 1.8f, -0.1f + 0.07f * static_cast<float>(k));
    SynthScene scene = sceneWithBrick(2.0f, 0.6f, orange);
    scene.seed = static_cast<std::uint64_t>(90 + k);
    const float h = static_cast<float>(scene.calib.color.height);
    // Move the brick towards the camera until its top face's lowest corner is 10-13 px
    // above the bottom row: the upper half of its near side face, inside the height band
    // of the top's cluster, then reaches the image's border.
    const float b0 = scene.boxes[0].b;
    bool found = false;
    for (int step = 0; step < 800 && !found; ++step) {
      scene.boxes[0].b = b0 - 0.0025f * static_cast<float>(step);
      int roi[4];
      scene.colorRoi(0, roi, 0.0f, 0);
      const float row = topFaceBottomRow(scene, 0);
      found = roi[3] >= scene.calib.color.height - 1 && row >= h - 13.0f && row <= h - 10.0f;
    }
    if (!found) continue;
    ++placed;
    const RoiRun run = runScene(scene, 0, -1, true);
    for (const Detection& d : run.detections) confirmed += distance(d.centerM, scene.topCenter(0)) < 0.05f ? 1 : 0;
  }
  ASSERT_GE(placed, 3);
  EXPECT_EQ(confirmed, placed);
}

TEST(GeometryStage, SameSeedSameResult) {
  SynthBox blue;
  blue.classId = 2;
  blue.lengthM = 1.2f;
  blue.yawRad = 0.7f;
  const SynthScene scene = sceneWithBrick(2.2f, 0.9f, blue);
  const RoiRun a = runScene(scene, 0);
  const RoiRun b = runScene(scene, 0);
  ASSERT_EQ(a.outcome, RoiOutcome::Confirmed);
  ASSERT_EQ(a.detections.size(), b.detections.size());
  for (std::size_t i = 0; i < a.detections.size(); ++i) {
    EXPECT_EQ(std::memcmp(&a.detections[i], &b.detections[i], sizeof(Detection)), 0);
  }
  EXPECT_EQ(std::memcmp(&a.debug.ground, &b.debug.ground, sizeof(Plane)), 0);
}

TEST(GeometryStage, FrameLoopDoesNotAllocate) {
  SynthScene scene;
  scene.cameraHeightM = 2.0f;
  scene.pitchRad = 1.0f;
  for (int i = 0; i < 3; ++i) {
    SynthBox box;
    box.classId = i;
    box.lengthM = i == 0 ? 0.3f : (i == 1 ? 0.6f : 1.2f);
    box.a = -0.6f + 0.6f * static_cast<float>(i);
    box.yawRad = 1.5707963f;
    box.b = scene.axisB();
    scene.boxes.push_back(box);
  }
  Image<std::uint16_t> depth;
  scene.renderDepth(depth);
  Image<std::uint8_t> classMap;
  scene.renderClassMap(classMap);
  GeometryStage stage;
  ASSERT_TRUE(stage.configure(Config::defaults(), scene.calib).isOk());
  FixedVector<Detection> out(32);
  RoiRequest reqs[3];
  for (int i = 0; i < 3; ++i) {
    reqs[i].classId = i;
    scene.colorRoi(static_cast<std::size_t>(i), reqs[i].colorRoi);
    reqs[i].classMap = classMap.view().asConst();
  }
  int confirmed = 0;
  const std::size_t allocations = test::countAllocations([&] {
    for (int frame = 0; frame < 100; ++frame) {
      FrameStats stats;
      out.clear();
      stage.beginFrame(depth.view().asConst(), stats);
      for (const RoiRequest& r : reqs)
        if (stage.verify(r, depth.view().asConst(), out, stats) == RoiOutcome::Confirmed) ++confirmed;
    }
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(confirmed, 300);
}

TEST(GeometryStage, DetectionCapacityIsCounted) {
  SynthBox red;
  const SynthScene scene = sceneWithBrick(1.5f, 0.9f, red);
  Image<std::uint16_t> depth;
  scene.renderDepth(depth);
  GeometryStage stage;
  ASSERT_TRUE(stage.configure(Config::defaults(), scene.calib).isOk());
  FrameStats stats;
  stage.beginFrame(depth.view().asConst(), stats);
  RoiRequest req;
  req.classId = 0;
  scene.colorRoi(0, req.colorRoi);
  FixedVector<Detection> out(1);
  EXPECT_EQ(stage.verify(req, depth.view().asConst(), out, stats), RoiOutcome::Confirmed);
  EXPECT_EQ(stage.verify(req, depth.view().asConst(), out, stats), RoiOutcome::Confirmed);
  EXPECT_EQ(out.size(), 1u);
  EXPECT_EQ(stats.get(Counter::DroppedDetections), 1u);
}


TEST(GeometryStage, TinyCapacitiesAreCountedNotCrashed) {
  SynthScene scene;
  scene.cameraHeightM = 1.6f;
  scene.pitchRad = 1.0f;
  for (int i = 0; i < 2; ++i) {
    SynthBox box;
    box.a = -0.25f + 0.5f * static_cast<float>(i);
    box.b = scene.axisB();
    scene.boxes.push_back(box);
  }
  Config config = Config::defaults();
  config.capacities.maxPlanes = 1;
  config.capacities.maxClusters = 1;
  config.capacities.maxRoiPoints = 16;
  config.geometry.minPlaneInliers = 3;
  config.geometry.minClusterPoints = 3;
  // The ROI of both bricks together.
  int both[4];
  unionRoi(scene, 0, 1, both);
  Image<std::uint16_t> depth;
  scene.renderDepth(depth);
  for (int pointCap : {16, 200, 40000}) {
    config.capacities.maxRoiPoints = pointCap;
    GeometryStage stage;
    ASSERT_TRUE(stage.configure(config, scene.calib).isOk());
    FrameStats stats;
    stage.beginFrame(depth.view().asConst(), stats);
    RoiRequest req;
    req.classId = 0;
    std::copy(both, both + 4, req.colorRoi);
    FixedVector<Detection> out(4);
    const RoiOutcome outcome = stage.verify(req, depth.view().asConst(), out, stats);
    EXPECT_LE(out.size(), 1u) << pointCap;
    if (pointCap == 16) {
      // The stride grows until the grid fits the capacity; nothing is written beyond it.
      EXPECT_GE(stage.lastRoi().stride, 16);
      EXPECT_LE(stage.lastRoi().points, 16);
      EXPECT_NE(outcome, RoiOutcome::Confirmed);
    }
    if (pointCap == 40000) {
      EXPECT_EQ(outcome, RoiOutcome::Confirmed);
      EXPECT_GT(stats.get(Counter::PlaneCapacityReached) + stats.get(Counter::DroppedClusters), 0u);
    }
  }
}

// A red brick 4.2-4.6 m away, on the ground or stacked on a grey box: the noise widens its
// depth outline to about its length (0.35 x 0.35 m in `hard`), so the outline's axes say
// nothing of its yaw, and a colour fit started on them ended 45 degrees off with the class
// left in its band (step 10c'''). The fit now starts from the outline's diagonals and its
// other axis as well, and step 10c''' applies on the second level too. 16 of these 16 views
// are confirmed; 14 without those two changes (one on the ground, one stacked).
TEST(GeometryStage, AFarRedTopWithASquareOutlineIsFittedAtItsOwnYaw) {
  int placed = 0, found = 0;
  for (int k = 0; k < 16; ++k) {
    SynthBox brick = brickOf(0, 0.3f, -0.75f + 0.1f * static_cast<float>(k));
    const bool stacked = k % 2 == 1;
    SynthScene scene = sceneWithBrick(3.0f + 0.05f * static_cast<float>(k % 5), 0.75f, brick);
    if (stacked) {
      SynthBox base;
      base.classId = -1;
      base.lengthM = base.widthM = 0.5f;
      base.a = scene.boxes[0].a;
      base.b = scene.boxes[0].b;
      base.yawRad = 0.3f;
      scene.boxes[0].baseM = 0.2f;
      scene.boxes.push_back(base);
    }
    scene.seed = static_cast<std::uint64_t>(1900 + k);
    if (!fullyInColour(scene, 0)) continue;
    ++placed;
    const RoiRun run = runScene(scene, 0, -1, true);
    EXPECT_LE(run.detections.size(), 1u) << "k " << k;
    for (const Detection& d : run.detections)
      if (distance(d.centerM, scene.topCenter(0)) < 0.1f) ++found;
  }
  ASSERT_GE(placed, 12);
  EXPECT_GE(found, placed - 1);
  std::printf("[ square red ] %d bricks: %d found\n", placed, found);
}

// Two bricks of one colour side by side, pointing at the camera and shifted along each other,
// the nearer one running out of the image at its bottom: they come as one cluster cut by the
// border, which was rejected whole as "partial" and took the fully seen brick with it
// (`hard`: two oranges side by side at 2.7 m). The cluster is cut into strips as in step
// 10c'; the cut strip stays partial and explains its side of the other's band (step 10i),
// and the whole one is confirmed on its colour fit. With the split off (maxSplitBricks 1)
// none is.
TEST(GeometryStage, ABrickBesideOneThatRunsOutOfTheImageIsConfirmed) {
  Config noSplit = Config::defaults();
  noSplit.geometry.maxSplitBricks = 1;
  int placed = 0, found = 0, foundWithoutSplit = 0;
  // Where a point of box i's top projects in the colour image.
  const auto topPixel = [](const SynthScene& scene, std::size_t i, float along, float across) {
    const SynthBox& f = scene.boxes[i];
    const float c = std::cos(f.yawRad), sn = std::sin(f.yawRad);
    const Point3f p = scene.at(f.a + c * along - sn * across, f.b + sn * along + c * across, f.baseM + f.heightM);
    const Eigen::Vector3f pc = transformPoint(scene.calib.depthToColor, Eigen::Vector3f(p.x, p.y, p.z));
    return projectPoint(scene.calib.color, pc);
  };
  for (int k = 0; k < 8; ++k) {
    const int classId = 1 + k % 3;
    const float length = classId == 1 ? 0.6f : (classId == 2 ? 1.2f : 1.8f);
    SynthBox brick = brickOf(classId, length, 1.5708f + 0.05f * static_cast<float>(k % 5 - 2));
    // The second brick beside the first, touching, and shifted along it towards the camera.
    SynthScene scene = sceneWithPair(2.4f + 0.1f * static_cast<float>(k % 4), 0.8f, brick, -0.3f * length, 0.202f,
                                     static_cast<std::uint64_t>(2100 + k));
    const auto w = static_cast<float>(scene.calib.color.width), h = static_cast<float>(scene.calib.color.height);
    const auto inView = [&](const Eigen::Vector2f& px) {
      return px.x() >= 4 && px.y() >= 4 && px.x() <= w - 5 && px.y() <= h - 5;
    };
    // Both moved towards the camera until the nearer end of the second one's top is out of
    // the image (a tenth of its length).
    const float b0 = scene.boxes[0].b, b1 = scene.boxes[1].b;
    const auto secondCut = [&] { return topPixel(scene, 1, -0.4f * length, 0.0f).y() > h; };
    for (float shift = 0; shift < 3.0f && !secondCut(); shift += 0.01f) {
      scene.boxes[0].b = b0 - shift;
      scene.boxes[1].b = b1 - shift;
    }
    bool firstInView = true;
    for (int corner = 0; corner < 4; ++corner)
      firstInView = firstInView && inView(topPixel(scene, 0, ((corner & 1) ? 0.5f : -0.5f) * length,
                                                   ((corner & 2) ? 0.5f : -0.5f) * 0.2f));
    if (!firstInView || !secondCut() || !inView(topPixel(scene, 1, 0.5f * length, 0.0f))) continue;
    ++placed;
    int roi[4];
    unionRoi(scene, 0, 1, roi);
    for (int pass = 0; pass < 2; ++pass) {
      const RoiRun run = runRoi(scene, classId, roi, true, pass == 0 ? Config::defaults() : noSplit);
      for (const Detection& d : run.detections) {
        const bool first = distance(d.centerM, scene.topCenter(0)) < 0.06f;
        if (first) ++(pass == 0 ? found : foundWithoutSplit);
        if (pass == 0) {
          EXPECT_TRUE(first) << "k " << k << ": a detection " << distance(d.centerM, scene.topCenter(0))
                             << " m from the whole brick";
        }
      }
    }
  }
  ASSERT_GE(placed, 6);
  EXPECT_GE(found, placed - 1);
  EXPECT_EQ(foundWithoutSplit, 0);
  std::printf("[ beside cut ] %d pairs: %d found (%d with no split)\n", placed, found, foundWithoutSplit);
}

}  // namespace
}  // namespace cuboid
