// SPDX-License-Identifier: MIT
// The geometry stage: a colour candidate's box in depth -> verified brick tops (no heap).
#pragma once

#include <cstdint>
#include <vector>

#include "core/fixed_vector.h"
#include "cuboid/camera.h"
#include "cuboid/config.h"
#include "cuboid/detection.h"
#include "cuboid/image_view.h"
#include "cuboid/status.h"
#include "geometry/brick_fit.h"
#include "geometry/depth_points.h"
#include "geometry/grid_cluster.h"
#include "geometry/ransac_plane.h"
#include "geometry/silhouette_fit.h"

namespace cuboid {

/// One colour candidate to verify.
struct RoiRequest {
  int classId = -1;                         ///< index into Config::classes
  int colorRoi[4] = {0, 0, -1, -1};         ///< x0 y0 x1 y1 inclusive, COLOUR pixels (enlarged box)
  ImageView<const std::uint8_t> classMap;   ///< optional, colour-sized: class+1 per pixel, 0 none
};

/// What verify() concluded. Only Confirmed appends detections; the detector reports the
/// other outcomes as unconfirmed regions.
enum class RoiOutcome {
  Confirmed,  ///< at least one brick top of the class was found
  TooClose,   ///< mean depth below GeometryParams::minDepthM: region only
  TooSmall,   ///< the colour box cannot hold the class's top face at the depth seen
  NoDepth,    ///< too few valid depth points (or bad input: class id, image size)
  NoGround,   ///< no ground plane in the ROI and none for the frame
  Rejected,   ///< ground found but no cluster passed the brick-top test
};
const char* roiOutcomeName(RoiOutcome o);

/// Where the ground of the last ROI came from.
enum class GroundSource { None, Roi, Frame };

/// Why a cluster was not accepted (for tests and debugging; the counters say the same).
enum class ClusterVerdict { Accepted, Partial, Height, Size, Area, Tilt, Hidden, Dropped, Range };

/// Inspection data of the last verify() call (fixed size, overwritten every call).
struct RoiDebug {
  static constexpr int kMaxClusters = 16;
  PixelBox depthBox;        ///< depth pixels examined
  int stride = 0;           ///< depth pixel stride used
  int points = 0;           ///< points collected
  float meanDepthM = 0;
  Point3f centroid;         ///< mean of the collected points
  int planes = 0;           ///< planes extracted in the ROI
  GroundSource groundSource = GroundSource::None;
  Plane ground;
  int clustersTested = 0;
  ClusterVerdict verdicts[kMaxClusters] = {};
  float lengthM[kMaxClusters] = {};  ///< measured sizes of the tested clusters
  float widthM[kMaxClusters] = {};
  float heightM[kMaxClusters] = {};
  SilhouetteScore colorFit[kMaxClusters] = {};  ///< step 10g's fit of accepted tops
};

/// Geometric verification of colour candidates (issue 4). Frames: depth camera frame, x
/// right, y down, z forward, metres. configure() is the only call that allocates; the frame
/// loop (beginFrame, verify) never touches the heap, and every capacity reached is counted
/// in FrameStats. Same input and seed give the same output on every platform.
///
/// Method, per ROI: map the colour box into depth (both intrinsics, the extrinsics and
/// the colour distortion); collect points on a stride chosen from the expected count;
/// extract planes by repeated RANSAC; pick the ground (the ROI plane that matches the
/// frame's ground, else the frame's ground; without a frame ground, the farthest plane
/// parallel to the largest); label points whose height above ground is near k*h for a
/// stack level k; cluster them on the organised grid; test each cluster: not cut by a
/// border, median height in [k*h - heightTol - noise, k*h + noise], oriented-rectangle
/// length/width and outline area against L x W, surface parallel to the ground. The
/// detection is the rectangle's centre at the measured height.
class GeometryStage {
public:
  /// Sizes all memory from the configuration and the image sizes. Errors: InvalidArgument
  /// for a bad calibration or configuration (the message names the field).
  Status configure(const Config& config, const CameraCalibration& calib);

  /// Once per frame: the frame's ground plane, fitted by RANSAC (largest plane) to every
  /// groundSampleStride-th depth pixel. Used by ROIs that see no ground of their own.
  /// An empty or wrongly sized depth image leaves the frame without ground.
  void beginFrame(ImageView<const std::uint16_t> depth, FrameStats& stats);

  /// Verifies one candidate and appends its confirmed tops to `out` (pixel = the centre
  /// projected into colour). A full `out` counts DroppedDetections. Never fails: bad
  /// input gives NoDepth.
  RoiOutcome verify(const RoiRequest& request, ImageView<const std::uint16_t> depth, FixedVector<Detection>& out,
                    FrameStats& stats);

  /// The frame ground of the last beginFrame(), or nullptr when there was none.
  const Plane* frameGround() const { return frameGroundValid_ ? &frameGround_ : nullptr; }
  /// The depth RMS at 1 m used since the last beginFrame(): geometry.noiseRmsAt1mM, or the
  /// noise measured on the frame's ground when that is over 1.25 times larger (at most
  /// geometry.maxNoiseGain times the configured value). Tops are then confirmed only up to
  /// confirmRangeM() = maxConfirmRangeM x sqrt(configured / used), the range at which the
  /// noise is what it is at maxConfirmRangeM otherwise.
  float noiseRmsAt1mM() const { return noiseRms_; }
  float confirmRangeM() const { return confirmRange_; }
  int frameGroundInliers() const { return frameGroundInliers_; }
  const RoiDebug& lastRoi() const;
  /// Whether the last verify() rejected a cluster at a top's height for being shorter (or
  /// smaller) than its brick: possibly one piece of a top cut by a plate of another colour.
  bool lastRoiHadUndersizedTop() const { return undersizedTop_; }
  const DepthRegistration& registration() const { return reg_; }

private:
  struct ClassDims {
    float lengthM, widthM, heightM;
  };
  float sigmaAt(float z) const { return noiseRms_ * z * z; }
  // Step 3 of beginFrame(): the frame's depth noise, measured on its ground.
  void measureNoise();
  static constexpr std::size_t kNoiseSamples = 1024;
  RansacParams ransacParams() const;
  // The local ground's height over the frame ground near the ROI's points (step 5a).
  bool localGroundOffset(float meanZ, const ImageView<const std::uint8_t>& classMap, float* offset);
  bool chooseGround(Plane* ground, GroundSource* source);
  // What testCluster() is given: a cluster as found, a strip cut from an oversized one
  // (tighter limits, not split again), or two pieces of one top joined across a plate of
  // another colour (step 10f; not split).
  // Level: the points of one stack level of a Whole cluster that spanned two (step 10b''').
  // CutStrip: a strip of a Whole cluster cut by the box or image border (step 10a): a Strip
  // that needs its colour fit, may fall short less, and explains its side when cut itself.
  enum class ClusterKind { Whole, Strip, Joined, Level, CutStrip };
  // Tests order_[begin, end) as one brick top; an oversized Whole one may be split (once)
  // into touching bricks of the class, each tested again as a Strip. True when it (or its
  // strips) gave a detection.
  bool testCluster(const RoiRequest& request, std::size_t begin, std::size_t end, ClusterKind kind,
                   FixedVector<Detection>& out, FrameStats& stats, bool* confirmed);
  // Step 10f: clusters that failed on their own, tested in pairs as the two pieces of a top
  // cut by a plate of another colour (geometry.maxPlateGapM).
  struct Piece;
  // Step 10i (see there): drops the ROI's tops (out[outBegin..]) whose colour runs on around
  // them; *confirmed says whether any top is left.
  void dropUnexplained(const RoiRequest& request, std::size_t outBegin, FixedVector<Detection>& out,
                       FrameStats& stats, bool* confirmed);
  void joinPieces(const RoiRequest& request, const ClassDims& dims, std::size_t n, FixedVector<Detection>& out,
                  FrameStats& stats, bool* confirmed);
  // Whether the ROI's other points between pieces a and b are mostly at their top's height
  // (a plate), among the first n points.
  bool plateBetween(const Piece& a, const Piece& b, const ClassDims& dims, std::size_t n);
  // Splits order_[begin, end) into `parts` equal strips across the rectangle axis (ux, uy)
  // (from `lo`, strip width `step`, metres in ground coordinates) and tests each strip.
  // Tests the points of order_[begin, end) with key(i) == k, for each k in firstKey ..
  // lastKey, as clusters of `kind` (shared by splitCluster and splitByLevel). True when one
  // gave a detection; otherwise *confirmed is as it was.
  template <class Key>
  bool testGroups(const RoiRequest& request, std::size_t begin, std::size_t end, int firstKey, int lastKey,
                  const Key& key, ClusterKind kind, FixedVector<Detection>& out, FrameStats& stats, bool* confirmed);
  // `kind` is Strip or CutStrip.
  bool splitCluster(const RoiRequest& request, std::size_t begin, std::size_t end, float ux, float uy, float lo,
                    float step, int parts, ClusterKind kind, FixedVector<Detection>& out, FrameStats& stats,
                    bool* confirmed);

  // Step 10c'': a cluster of two touching bricks, told apart on the colour mask.
  // Step 10b'': true when the points over the inner half of the class's top, posed at (a, b)
  // with length axis (ca, sa) at level kh, lie lower than the level by more than their
  // median's noise.
  bool lowTopPoints(const ClassDims& dims, float kh, float a, float b, float ca, float sa, float sigma);
  // Step 10b''': tests the points of each stack level of order_[begin, end) as a cluster of
  // their own, when at least two levels hold minClusterPoints. True when one gave a detection.
  // sigma: a point's noise at the cluster's depth zc.
  bool splitByLevel(const RoiRequest& request, std::size_t begin, std::size_t end, const ClassDims& dims,
                    float sigma, float zc, FixedVector<Detection>& out, FrameStats& stats, bool* confirmed);
  // Of each point of the Whole cluster order_[begin, end): the median height of the
  // cluster's points in the (2r + 1)^2 grid cells around it (levelHeights_, by point).
  const float* neighbourhoodHeights(std::size_t begin, std::size_t end, int r);
  // Step 10c'': the pair as one box twice the brick across the cut, its halves refined (see
  // the .cpp); true with their poses, scores and the pair's band.
  bool fitPairAsOne(const RoiRequest& request, const ClassDims& dims, const BoxOnPlane& box, const float outline[2],
                    float yawRad, float lengthM, float widthM, bool sideBySide, float reach, BoxPose pose[2],
                    SilhouetteScore score[2], PairBand* bands);
  bool splitByColour(const RoiRequest& request, const ClassDims& dims, float kh, const float outline[2], float yawRad,
                     float ca, float sa, float lengthM, float widthM, float medianH, float sigma,
                     FixedVector<Detection>& out, FrameStats& stats, bool* confirmed);
  // The class's box on the current ROI's ground, its top at topM (step 10g).
  BoxOnPlane brickBox(const ClassDims& dims, float topM) const;
  // A detection of a top centred at (a, b) in the ground basis, at height topH, its length
  // axis (ca, sa) at yawRad; its reported height is the measured one, heightM (the cluster's
  // median).
  Detection makeDetection(int classId, float a, float b, float topH, float yawRad, float ca, float sa, float lengthM,
                          float widthM, float heightM) const;

  bool configured_ = false;
  bool undersizedTop_ = false;  // see lastRoiHadUndersizedTop()
  GeometryParams params_;
  float cosMaxTilt_ = 1;
  int maxPlanes_ = 4;
  int maxClusters_ = 32;
  std::vector<ClassDims> classes_;  // sized in configure(), read-only afterwards
  DepthRegistration reg_;
  RansacPlane ransac_;
  GridClusterer clusterer_;
  SilhouetteFit colorFit_;

  // Per-ROI work space (capacity = capacities.maxRoiPoints).
  FixedVector<Point3f> points_;
  FixedVector<std::int32_t> cells_;        // grid cell -> point index or PointGrid::k*
  FixedVector<std::uint32_t> cellOf_;      // point -> grid cell
  FixedVector<Point2f> colorPx_;           // point -> colour pixel
  FixedVector<std::uint8_t> planeLabels_;  // point -> plane index or kFree
  FixedVector<std::uint8_t> groups_;       // point -> 1 = top candidate (near some k*h), 0 = not
  FixedVector<std::uint32_t> candidates_;  // the points of group 1, in point order
  FixedVector<float> heights_;             // point -> height above ground
  FixedVector<float> zs_;                  // point -> its z (points_[i].z, contiguous for step 7)
  FixedVector<std::int32_t> clusterOf_;    // point -> cluster id or -1
  FixedVector<std::uint32_t> order_;       // points sorted by cluster, then joined pieces (2x capacity)
  FixedVector<std::uint32_t> clusterStart_;  // first entry of each cluster in order_
  FixedVector<std::uint32_t> cursor_;        // fill position of each cluster
  FixedVector<std::int32_t> clusterSize_;    // step 9: each cluster's size, then its number
  // A cluster that failed on its own (step 10f): its range in order_ and its outline's
  // bounding box in ground coordinates (e1, e2).
  struct Piece {
    std::uint32_t begin, end;
    std::int32_t cluster;  // its id in clusterOf_
    float lo[2], hi[2];
    float mean[2];  // centre of its points (ground coordinates)
    float meanH;    // mean height of its points
  };
  FixedVector<Piece> pieces_;
  // Every top the current ROI put out: its box and pose, whether step 10i judges it (a
  // colour-fitted first-level top), and its index in `out`.
  struct TopBox {
    BoxOnPlane box;
    BoxPose pose;
    bool judged;
    bool dropped;
    std::uint32_t index;
  };
  FixedVector<TopBox> tops_;
  // Clusters rejected as cut (Whole clusters, and strips of a cut cluster, ClusterKind::
  // CutStrip): a brick that runs out of the box or image, which explains its side of a
  // neighbour's band in step 10i. (Past its capacity a cut one explains nothing: a whole top
  // beside it may be dropped, none is kept that would not be.)
  FixedVector<TopBox> cutNeighbours_;
  FixedVector<GrownSilhouette> topSilhouettes_;  // of tops_, made once per ROI by step 10i
  FixedVector<Point2f> flat_;              // cluster points in ground coordinates
  // Every point in ground coordinates (e1, e2), made by the ROI's second plateBetween() that
  // scans the points (groundXYReady_; plateScans_ counts the ROI's scans).
  FixedVector<Point2f> groundXY_;
  bool groundXYReady_ = false;
  int plateScans_ = 0;
  FixedVector<Point2f> hull_;
  FixedVector<float> scratch_;
  FixedVector<float> scratch2_;
  FixedVector<float> levelHeights_;  // point -> its neighbourhood's median height (step 10b''')
  FixedVector<float> groundHeights_;  // heights of the points that may be ground (step 5a), in point order
  // One grid row of step 3, deprojected and registered at once (DepthRegistration::mapRow;
  // sized to the depth width in configure()).
  std::vector<float> rowX_, rowY_, rowZ_, rowCu_, rowCv_;
  std::vector<float> rowCols_;  // DepthRegistration::columnTerms of the grid being mapped
  std::vector<std::int32_t> rowSel_;  // step 3: the columns of one grid row that hold points
  DepthRegistration::RowOut rowOut() { return {rowX_.data(), rowY_.data(), rowZ_.data(), rowCu_.data(), rowCv_.data()}; }
  static constexpr int kGroundBins = 512;
  int groundHist_[kGroundBins] = {};
  FixedVector<Plane> planes_;
  FixedVector<Point3f> planeCentroids_;
  FixedVector<int> planeInliers_;
  int gridW_ = 0, gridH_ = 0, stride_ = 1;
  // Ground basis of the current ROI: e1 = camera x projected on the plane, e2 = n x e1.
  float e1_[3] = {1, 0, 0}, e2_[3] = {0, 1, 0};
  Plane ground_;

  // Frame ground.
  FixedVector<Point3f> framePoints_;
  FixedVector<std::uint8_t> frameLabels_;
  FixedVector<float> frameScratch_;  // measureNoise()'s residuals
  // The depth RMS at 1 m this frame's tests use: noiseRmsAt1mM, or more when the frame's
  // ground shows more (measureNoise(); see lastNoiseRmsAt1mM()).
  float noiseRms_ = 0.004f;
  float confirmRange_ = 6.5f;  // maxConfirmRangeM, shorter by sqrt(noise ratio) when noisier
  Plane frameGround_;
  bool frameGroundValid_ = false;
  int frameGroundInliers_ = 0;

  // Mutable: lastRoi() fills in the centroid's x and y on demand (centroidPending_).
  mutable RoiDebug debug_;
  mutable bool centroidPending_ = false;
};

}  // namespace cuboid
