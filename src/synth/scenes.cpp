// SPDX-License-Identifier: MIT
// The named scene difficulties of `cuboid synth` and the D435-like calibration they use.
#include <cstring>

#include "synth/raycast.h"
#include "synth/scene_generator.h"

namespace cuboid::synth {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr unsigned kConcrete = 1u << static_cast<unsigned>(Ground::Concrete);
constexpr unsigned kSand = 1u << static_cast<unsigned>(Ground::Sand);
constexpr unsigned kGrass = 1u << static_cast<unsigned>(Ground::Grass);

// Each make*() documents its intent in `summary` (printed by `cuboid synth --help`).
// Altitudes are of the depth camera above the ground; bricks are 0.2 m high, so a top
// face is 0.2 m (0.4 m stacked) nearer than the ground.

// easy: what a detector must always get right. Little light change, few holes.
SceneSpec makeEasy() {
  SceneSpec s;
  s.name = "easy";
  s.summary = "nadir (<= 8 deg), 1-3 m, concrete, 2-4 separate bricks, mild light";
  s.minAltitudeM = 1.0, s.maxAltitudeM = 3.0, s.maxTiltRad = 8 * kDeg, s.maxRollRad = 3 * kDeg;
  s.minBricks = 2, s.maxBricks = 4, s.magnetProb = 0.5;
  s.groundMask = kConcrete;
  s.lightGradient = 0.05, s.whiteBalance = 0.02, s.colorNoiseDn = 1.5;
  s.dropoutFrac = 0.001, s.holeFrac = 0.002;
  return s;
}

// medium: the typical field case; every effect present at moderate strength.
SceneSpec makeMedium() {
  SceneSpec s;
  s.name = "medium";
  s.summary = "0-25 deg tilt, 1-4 m, any ground, 4-7 bricks, some touching/stacked/cut by the border";
  s.minAltitudeM = 1.0, s.maxAltitudeM = 4.0, s.maxTiltRad = 25 * kDeg, s.maxRollRad = 8 * kDeg;
  s.minBricks = 4, s.maxBricks = 7, s.touchProb = 0.2, s.stackProb = 0.15, s.outOfViewProb = 0.1;
  s.magnetProb = 0.7;
  s.groundMask = kConcrete | kSand | kGrass, s.maxGrassPatches = 2, s.maxPlates = 1;
  s.lightGradient = 0.15, s.shadowProb = 0.3, s.whiteBalance = 0.04, s.colorNoiseDn = 2.5;
  return s;
}

// hard: oblique views shrink and shear the top faces, grass competes with green, stacks
// and touching bricks merge in colour, shadows darken tops, and the lens is distorted.
SceneSpec makeHard() {
  SceneSpec s;
  s.name = "hard";
  s.summary = "oblique 20-45 deg, 2-6 m, grass or sand, 6-10 bricks, touching, stacked, strong light, shadows";
  s.minAltitudeM = 2.0, s.maxAltitudeM = 6.0, s.minTiltRad = 20 * kDeg, s.maxTiltRad = 45 * kDeg;
  s.maxRollRad = 15 * kDeg;
  s.minBricks = 6, s.maxBricks = 10, s.touchProb = 0.35, s.stackProb = 0.3, s.outOfViewProb = 0.2;
  s.magnetProb = 1.0;
  s.groundMask = kGrass | kSand, s.maxGrassPatches = 2, s.maxPlates = 2, s.maxWrongBoxes = 1;
  s.lightGradient = 0.3, s.shadowProb = 1.0, s.whiteBalance = 0.08, s.colorNoiseDn = 4;
  s.colorDistortion = true, s.dropoutFrac = 0.006, s.holeFrac = 0.02;
  return s;
}

// distractors: a precision test; almost everything brick-coloured is not a brick.
SceneSpec makeDistractors() {
  SceneSpec s;
  s.name = "distractors";
  s.summary = "grass patches, flat brick-coloured plates, wrong-size boxes, 0-2 real bricks";
  s.minAltitudeM = 1.5, s.maxAltitudeM = 4.0, s.maxTiltRad = 20 * kDeg, s.maxRollRad = 8 * kDeg;
  s.minBricks = 0, s.maxBricks = 2, s.magnetProb = 0.5;
  s.groundMask = kConcrete | kSand | kGrass, s.maxGrassPatches = 3;
  s.minPlates = 2, s.maxPlates = 5, s.minWrongBoxes = 1, s.maxWrongBoxes = 2;
  s.lightGradient = 0.15, s.shadowProb = 0.3, s.whiteBalance = 0.04, s.colorNoiseDn = 2.5;
  return s;
}

// close: near the minimum range; long bricks cannot fit in the colour view (they fall
// back to lying across the border and are then not visible).
SceneSpec makeClose() {
  SceneSpec s;
  s.name = "close";
  s.summary = "camera 0.3-1 m above the brick tops (0.5-1.2 m above ground), 1-3 bricks, mostly cut by the border";
  s.minAltitudeM = 0.5, s.maxAltitudeM = 1.2, s.maxTiltRad = 15 * kDeg, s.maxRollRad = 8 * kDeg;
  s.minBricks = 1, s.maxBricks = 3, s.touchProb = 0.2, s.outOfViewProb = 0.2, s.magnetProb = 0.8;
  s.groundMask = kConcrete | kSand;
  s.lightGradient = 0.1, s.whiteBalance = 0.03, s.colorNoiseDn = 2;
  return s;
}

// far: bricks a few pixels wide, depth RMS of 6-25 cm (z^2 law), much ground beyond 10 m.
SceneSpec makeFar() {
  SceneSpec s;
  s.name = "far";
  s.summary = "4-8 m, 0-30 deg tilt, any ground, 4-8 bricks (small in the image, noisy depth)";
  s.minAltitudeM = 4.0, s.maxAltitudeM = 8.0, s.maxTiltRad = 30 * kDeg, s.maxRollRad = 8 * kDeg;
  s.minBricks = 4, s.maxBricks = 8, s.touchProb = 0.2, s.stackProb = 0.15, s.outOfViewProb = 0.1;
  s.magnetProb = 0.7;
  s.groundMask = kConcrete | kSand | kGrass, s.maxGrassPatches = 2, s.maxPlates = 1;
  s.lightGradient = 0.15, s.shadowProb = 0.3, s.whiteBalance = 0.04, s.colorNoiseDn = 2.5;
  return s;
}

// magnets: medium's views, grounds and bricks, but every brick carries a magnet plate and
// most plates are white and span the brick's width (some teams' models, BRICKS.md), so a
// top's colour comes in two pieces with a 0.15 m gap.
SceneSpec makeMagnets() {
  SceneSpec s = makeMedium();
  s.name = "magnets";
  s.summary = "as medium, every brick with a magnet plate, 70% of them white and brick-wide (0.15 x 0.2 m)";
  s.magnetProb = 1.0, s.whitePlateProb = 0.7;
  return s;
}

// sample: the bundled fixture's scene; guaranteed to show every class and both
// distractor kinds in each frame, at a height where even orange fits in view.
SceneSpec makeSample() {
  SceneSpec s;
  s.name = "sample";
  s.summary = "the bundled fixture: 2.5-3.5 m, <= 15 deg, all four classes, a plate and a wrong-size box";
  s.minAltitudeM = 2.5, s.maxAltitudeM = 3.5, s.maxTiltRad = 15 * kDeg, s.maxRollRad = 5 * kDeg;
  s.minBricks = 4, s.maxBricks = 6, s.touchProb = 0.2, s.stackProb = 0.2, s.magnetProb = 0.7;
  s.groundMask = kConcrete | kSand | kGrass, s.maxGrassPatches = 1;
  s.minPlates = 1, s.maxPlates = 1, s.minWrongBoxes = 1, s.maxWrongBoxes = 1;
  s.lightGradient = 0.1, s.shadowProb = 0.3, s.whiteBalance = 0.03, s.colorNoiseDn = 2;
  return s;
}

const SceneSpec kScenes[] = {makeEasy(), makeMedium(), makeHard(), makeDistractors(),
                             makeClose(), makeFar(),    makeMagnets(), makeSample()};

}  // namespace

Span<const SceneSpec> builtinScenes() { return {kScenes, sizeof(kScenes) / sizeof(kScenes[0])}; }

const SceneSpec* findScene(const char* name) {
  for (const SceneSpec& s : kScenes) {
    if (std::strcmp(s.name, name) == 0) return &s;
  }
  return nullptr;
}

CameraCalibration d435Calibration(bool distortion) {
  // Numbers of one real D435i unit (../shared/D435.md sec. 6, from librealsense's
  // unit-tests/dds/d435i.py): depth 848x480 and colour 640x360 intrinsics, depth->colour
  // translation (+15.08, +0.005, +0.17) mm and a rotation within 3.1e-3 of identity.
  CameraCalibration c;
  c.depthScaleM = 0.001;
  c.depth.width = kDepthWidth, c.depth.height = kDepthHeight;
  c.depth.fx = 418.26, c.depth.fy = 418.26, c.depth.ppx = 424.16, c.depth.ppy = 238.24;
  c.color.width = kColorWidth, c.color.height = kColorHeight;
  c.color.fx = 454.04, c.color.fy = 454.21, c.color.ppx = 323.48, c.color.ppy = 180.95;
  if (distortion) {
    // Small lens terms (the unit above reports zeros; real colour modules show |k1| of a
    // few hundredths). Chosen, not measured.
    c.color.model = DistortionModel::BrownConrady;
    const double k[5] = {-0.045, 0.031, 0.0006, -0.0004, 0.0};
    for (int i = 0; i < 5; ++i) c.color.coeffs[i] = k[i];
  }
  // R = Rz(az) Ry(ay) Rx(ax) with milliradian angles: off-diagonals below 3.1e-3.
  double sx, cx, sy, cy, sz, cz;
  sinCos(0.0021, &sx, &cx);
  sinCos(-0.0029, &sy, &cy);
  sinCos(0.0012, &sz, &cz);
  const double r[9] = {cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx,
                       sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx,
                       -sy,     cy * sx,                cy * cx};
  for (int i = 0; i < 9; ++i) c.depthToColor.rotation[i] = r[i];
  c.depthToColor.translation[0] = 0.01508;
  c.depthToColor.translation[1] = 0.000005;
  c.depthToColor.translation[2] = 0.00017;
  return c;
}

}  // namespace cuboid::synth
