// SPDX-License-Identifier: MIT
// Synthetic D435-like colour + depth frames of MBZIRC bricks, with ground truth, by ray casting.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "cuboid/camera.h"
#include "cuboid/config.h"
#include "cuboid/image_view.h"
#include "cuboid/span.h"
#include "cuboid/status.h"
#include "io/truth_jsonl.h"

namespace cuboid::synth {

/// Colour and depth stream sizes the generator renders (the D435's 640x360 colour and
/// 848x480 depth modes, ../shared/D435.md sec. 6).
constexpr int kColorWidth = 640, kColorHeight = 360;
constexpr int kDepthWidth = 848, kDepthHeight = 480;
/// Scene objects a frame can hold (bricks + distractor boxes, and ground patches).
constexpr int kMaxBoxes = 48;
constexpr int kMaxPatches = 16;

/// Ground materials. Grass is a deliberate colour distractor (green, high-frequency).
enum class Ground : std::uint8_t { Concrete = 0, Sand = 1, Grass = 2 };

/// The knobs of one scene difficulty. Every range is inclusive; probabilities are 0..1.
/// Angles in radians, distances in metres. A spec is plain data: tests build their own.
struct SceneSpec {
  const char* name = "custom";
  const char* summary = "";
  // Camera (a drone): height of the depth camera above the ground, tilt of the optical
  // axis from nadir (straight down), roll about the optical axis; yaw is uniform.
  double minAltitudeM = 1.0, maxAltitudeM = 3.0;
  double minTiltRad = 0.0, maxTiltRad = 0.0;
  double maxRollRad = 0.0;
  // Real bricks of the configured classes. The first four cycle through the classes so a
  // frame with >= 4 bricks shows every class.
  int minBricks = 0, maxBricks = 0;
  double touchProb = 0;      ///< a brick is laid side by side against an earlier one
  double stackProb = 0;      ///< a brick is laid on top of an earlier one (truth height 2h)
  double outOfViewProb = 0;  ///< a brick is placed across the colour image border
  double magnetProb = 0;     ///< a brick carries a magnet plate of a slightly different shade
  double whitePlateProb = 0; ///< a magnet plate is instead white and as wide as the brick
  // Ground and distractors.
  unsigned groundMask = 1u << static_cast<unsigned>(Ground::Concrete);  ///< bit per Ground allowed
  int maxGrassPatches = 0;   ///< green grass patches on a non-grass ground
  int minPlates = 0, maxPlates = 0;          ///< flat brick-coloured patches (no height)
  int minWrongBoxes = 0, maxWrongBoxes = 0;  ///< brick-coloured boxes of a wrong size
  // Light and colour.
  double lightGradient = 0;  ///< brightness change across the image, fraction (0.3 = +-30 %)
  double shadowProb = 0;     ///< chance the sun casts shadows in a frame
  double whiteBalance = 0;   ///< per-channel gain spread, fraction
  double colorNoiseDn = 2;   ///< colour noise RMS, 8-bit steps
  bool colorDistortion = false;  ///< colour lens with small Brown-Conrady coefficients
  // Depth.
  double subpixel = 0.08;    ///< stereo matching RMS, pixels (D435.md sec. 6 planning value)
  double dropoutFrac = 0.003;///< fraction of depth pixels randomly invalid (isolated)
  double holeFrac = 0.01;    ///< fraction of the image in small invalid blobs
};

/// The built-in named scenes (easy, medium, hard, distractors, close, far, magnets, sample).
Span<const SceneSpec> builtinScenes();
/// The built-in scene called `name`, or nullptr.
const SceneSpec* findScene(const char* name);

/// The D435-like calibration the generator renders with: depth fx = fy = 418.26 at
/// 848x480, colour fx 454.04 / fy 454.21 at 640x360, depth->colour t = (15.08, 0.005,
/// 0.17) mm with a rotation of a few milliradians (all from ../shared/D435.md sec. 6).
/// `distortion` adds small Brown-Conrady colour coefficients. depth_scale 0.001.
CameraCalibration d435Calibration(bool distortion);

/// Per-brick facts the truth file does not carry, index-aligned with TruthFrame::bricks.
struct BrickInfo {
  int classId = 0;         ///< index into Config::classes
  int level = 1;           ///< 1 = on the ground, 2 = on another brick
  double topHeightM = 0;   ///< top face above the ground (level * class height)
  bool magnet = false;     ///< carries a magnet plate
  bool whitePlate = false; ///< ... and the plate is white and brick-wide (covers the centre)
  double topCorners[4][3] = {};  ///< top-face corners, depth camera frame, metres
  double lengthM = 0, widthM = 0, heightM = 0;  ///< the box's size
};

/// What a rendered frame contained, for tests and debugging.
struct SceneInfo {
  Ground ground = Ground::Concrete;
  double altitudeM = 0;                ///< depth camera above the ground
  double tiltRad = 0;                  ///< optical axis from nadir
  Eigen::Vector3d groundNormal{0, 0, -1};  ///< ground plane n.p + d = 0, depth camera frame
  double groundD = 0;                  ///< (n is the unit normal pointing up, towards the sky)
  int wrongBoxes = 0, plates = 0, grassPatches = 0;
  std::vector<BrickInfo> bricks;       ///< one per truth brick
};

/// Renders frames of one scene spec. Each frame is an independent random scene drawn from
/// (seed, frame index): the same seed and index give the same bytes (own PRNG, no libm
/// in branching decisions, no std distributions).
class SceneGenerator {
public:
  /// `config` supplies the brick classes (names, sizes); colours are chosen per class name
  /// (red, green, blue, orange; others get a neutral colour). Allocates its noise buffers.
  SceneGenerator(const SceneSpec& spec, std::uint64_t seed, const Config& config = Config::defaults());

  const CameraCalibration& calibration() const { return calib_; }
  const SceneSpec& spec() const { return spec_; }

  /// Depth noise RMS of the model at range zM: z^2 * subpixel / (fx * baseline)
  /// (../shared/D435.md sec. 6, "Depth noise model").
  double depthNoiseRmsM(double zM) const;

  /// Renders frame `frameIndex` into `color` (640x360) and `depth` (848x480, Z16 at
  /// depth_scale 0.001; 0 = no depth) and fills `truth` (frame = frameIndex; every real
  /// brick of the scene, centres of top faces in the depth camera frame, `visible` per
  /// ../shared/RECORDING.md). `info`, when given, receives the scene's hidden facts.
  /// Errors: InvalidArgument when an image has the wrong size.
  Status render(std::uint32_t frameIndex, const ImageView<Rgb8>& color, const ImageView<std::uint16_t>& depth,
                io::TruthFrame& truth, SceneInfo* info = nullptr);

private:
  SceneSpec spec_;
  std::uint64_t seed_;
  Config config_;
  CameraCalibration calib_;
  std::vector<float> noiseField_;  ///< per-frame white noise, depth-sized, blurred on use
  /// Undistorted normalised (x, y) of each of the colour image's 2x2 subsamples, row-major
  /// on the 1280x720 subsample grid; filled once (inverting the lens is the costly part).
  std::vector<double> colorRays_;
};

}  // namespace cuboid::synth
