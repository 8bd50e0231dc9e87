// SPDX-License-Identifier: MIT
// Geometry stage: ROI mapping, RANSAC ground, grid clustering and the brick-top test.
#include "geometry/geometry_stage.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

namespace cuboid {
namespace {

constexpr std::uint8_t kFree = 0xFF;
// Outline quantile: robust to single stray points; corrected exactly for uniform sampling.
constexpr float kOutlineQuantile = 0.01f;
// Cells of the coarse pass that narrows an ROI's depth box to the depths seen (step 1b).
constexpr long kProbeCells = 256;
// A colour fit whose silhouette holds fewer of the class's pixels than this is not used (no
// mask there: another colour's brick in front, a wrong class map). A white magnet plate
// covers up to half of a red top, so a true fit may hold little more than half.
constexpr float kMinFitAgreement = 0.35f;
// ... nor one whose band holds at least this share of the class: then the class's colour
// covers the ground around the top too (sand read as orange under a warm white balance) and
// nothing holds the fit, which wanders within its reach. On the synthetic sets a true top's
// band held at most 0.83 of the class (two touching bricks of one colour).
constexpr float kMaxFitSpill = 0.9f;
// Step 10g: the colour fit may move a top whose length depth saw whole this far along it
// (plus half the outline's shortfall and twice the noise).
constexpr float kAlongSlackM = 0.05f;
// Step 10h: a colour-fitted top is rejected when more than this share of its top face's
// pixels are of another class. Of the 2,352 tops output on the 42 synthetic sets, the 33 over
// 0.2 were 29 tops partly hidden by another brick (17 of them over 0.4), two placed 23-24 cm
// off (0.28, 0.42) and two 6 cm off (0.29); no fully visible top placed within 5 cm had
// over 0.2.
constexpr float kMaxTopHidden = 0.4f;
// Step 10i: a colour-fitted first-level top is dropped when more than this share of the band
// (kUnexplainedBandPx wide) around its silhouette is its class and explained by no other top.
// On the 42 synthetic sets and 20 fresh ones, of 2,132 tops of bricks within 6 m two had
// over 0.25 (0.27, 0.31); the wrong-size boxes passed as bricks had 0.25-0.31 (0.25 m cubes)
// and 0.47-0.50 (0.45 x 0.3 x 0.12 m boxes), two red bricks taken as one 0.48-0.50.
constexpr float kMaxUnexplainedSpill = 0.3f;
// ... unless the ring kFarRingM farther out holds the class as much: there the ground itself
// reads as the class (orange tops on sand with red x 1.08, blue x 0.92 had 0.69-0.85 in the
// band), and the colour tells no size.
constexpr float kFarRingM = 0.25f;
constexpr int kMaxFarRingPx = 60;
constexpr int kUnexplainedBandPx = 3;
// The pixel widths above were tuned on the D435's 640x360 colour stream (fx 454.04 px). A
// band that absorbs a pose's misfit and an edge's blur covers an angle, not a pixel count: at
// another colour resolution it scales with the focal length (at least one pixel).
constexpr double kTunedColorFx = 454.04;
int scaledPx(int px, double colorFx) {
  const long v = std::lround(static_cast<double>(px) * colorFx / kTunedColorFx);
  return v < 1 ? 1 : (v > 1024 ? 1024 : static_cast<int>(v));
}
// Step 10c'': each of a colour pair's fits must hold this share of the class, and of the
// pair's bands at most this share may be the class outside both.
constexpr float kMinPairAgreement = 0.85f;
constexpr float kMaxPairUnexplained = 0.15f;
// Step 10c'': a pair fitted as one box twice a brick across may hold this share of the class
// in its band (its own, as fitted: two to eight pixels). At 0.2 and 0.15, red boxes of 0.45 x
// 0.3 x 0.12 m at 4.4-5.5 m came out as red pairs (10 and 4 more false positives on the
// pooled and held-out `hard` sets); at 0.1 none did, and 7 more bricks were found there, in
// `far` and on fresh seeds.
constexpr float kMaxDoubleSpill = 0.1f;
// Step 10c''': a top too wide in depth is one brick when its colour fit holds this share of
// the class and at most this share of the band around it is the class.
constexpr float kMinSingleAgreement = 0.95f;
constexpr float kMaxSingleSpill = 0.2f;
// Step 10c''': an outline at least this wide for its length does not tell the top's yaw.
constexpr float kSquareOutlineRatio = 0.8f;
// Step 10g: a colour fit that ends this close to its reach goes on once more from there.
constexpr float kReachMarginM = 0.02f;
// Step 10b''': a cluster is split by level only while the noise is under this share of a brick.
constexpr float kLevelSplitSigmaFrac = 0.3f;
// ... and where its heights have a mode at each level: the half width of the windows
// (in bricks) counted at either level and halfway between.
constexpr float kLevelModeWindow = 0.15f;
// ... each point judged by the median height of its grid neighbourhood, at most this radius
// in cells.
constexpr int kLevelSmoothMaxR = 3;
// Step 10g: a top split by level may be moved this far by its colour fit.
constexpr float kLevelFitShiftM = 0.05f;
// Step 10b'''': a top is higher than the class's when more than this share of the points
// over its inner half lie above the level's band (where that band is narrow).
constexpr float kMaxAboveBandFrac = 0.25f;
// Step 10b'': a fitted top's own median may lie this much lower than its noise allows.
constexpr float kLowTopSlackM = 0.01f;
constexpr int kMinTopPoints = 8;
// Step 10a: at the image's border where "down" runs out of the image, the points at the
// border that leave a top whole, as a fraction of the grid cells across a brick's width (a
// whole top near it: 0.1-0.9 of them, at corners fewer; one cut across it: 1.0-1.6).
constexpr float kImageSideFrac = 0.5f;
// A 1% quantile of a uniformly sampled edge blurred by Gaussian noise of sigma lies about
// this many sigma outside the edge (solved numerically for side/sigma around 10).
constexpr float kEdgeBlurSigmas = 0.9f;
// The median of N(0, 1) cut below at a, for a = -3, -2.75, ..., 0: Phi^-1((1 + Phi(a)) / 2).
// Tabulated (linear between), so that no libm function enters the decision it feeds.
constexpr float kCutMedian[13] = {0.0017f, 0.0037f, 0.0078f, 0.0153f, 0.0285f, 0.0502f, 0.0838f,
                                  0.1328f, 0.2002f, 0.2880f, 0.3969f, 0.5263f, 0.6745f};

float cutMedian(float a) {
  if (!(a > -3.0f)) return 0.0f;
  if (a >= 0.0f) return kCutMedian[12];
  const float t = (a + 3.0f) * 4.0f;
  const int i = std::min(11, static_cast<int>(t));
  const float f = t - static_cast<float>(i);
  return kCutMedian[i] + f * (kCutMedian[i + 1] - kCutMedian[i]);
}

std::uint64_t mixSeed(std::uint64_t seed, std::uint64_t salt) {
  SplitMix64 g(seed ^ (salt * 0x9E3779B97F4A7C15ULL));
  return g.next();
}

float dot3(const float a[3], const Point3f& p) { return a[0] * p.x + a[1] * p.y + a[2] * p.z; }

float clamp01(float v) { return v < 0 ? 0 : (v > 1 ? 1 : v); }

// Four floats or ints in one register (GCC/Clang vector extension: SSE on x86-64, NEON on
// aarch64), for step 3's comparisons: a lane's comparison is the scalar one, giving -1 (true)
// or 0.
using Float4 = float __attribute__((vector_size(16)));
using Int4 = std::int32_t __attribute__((vector_size(16)));
Float4 splat4(float v) { return Float4{v, v, v, v}; }
Int4 splatInt4(std::int32_t v) { return Int4{v, v, v, v}; }

// The q- and (1-q)-quantiles of v[0, n) (reordered), n >= 1.
void quantilePair(float* v, std::size_t n, float q, float* lo, float* hi) {
  const auto l = static_cast<std::size_t>(q * static_cast<float>(n - 1));
  const std::size_t h = n - 1 - l;
  std::nth_element(v, v + l, v + n);
  *lo = v[l];
  std::nth_element(v, v + h, v + n);
  *hi = v[h];
}

// A 32-bit word of four bytes in memory order (b[0] first), whatever the byte order: masks
// built so select the same bytes of a word loaded with memcpy on every platform.
std::uint32_t wordOf(std::uint8_t b0, std::uint8_t b1, std::uint8_t b2, std::uint8_t b3) {
  const std::uint8_t b[4] = {b0, b1, b2, b3};
  std::uint32_t w = 0;
  std::memcpy(&w, b, sizeof w);
  return w;
}

// The tests anyLabelNear() makes: on one label (near the border), or on the window's three
// rows at once, each a word whose bytes 1 .. 3 (memory order) are the row's three labels
// and whose byte 0 is the pixel left of them, which must not count.
struct AnyClass {  // a pixel of any class
  bool operator()(std::uint8_t l) const { return l != 0; }
  bool anyInRows(std::uint32_t t, std::uint32_t m, std::uint32_t b) const {
    return ((t | m | b) & wordOf(0, 0xFF, 0xFF, 0xFF)) != 0;
  }
};
struct ClassIs {  // a pixel of class label `want`
  std::uint8_t want;
  bool operator()(std::uint8_t l) const { return l == want; }
  bool anyInRows(std::uint32_t t, std::uint32_t m, std::uint32_t b) const {
    // A byte equal to `want` is a zero byte of the word xor `want` in every byte; byte 0 is
    // set non-zero. (v - 0x01..01) & ~v & 0x80..80 is non-zero exactly when some byte of v
    // is zero (a borrow can mark a byte above a zero one, never a word without one), so the
    // three rows' marks are or-ed and tested once.
    const std::uint32_t pattern = 0x01010101u * want, skipFirst = wordOf(0xFF, 0, 0, 0);
    const auto marks = [](std::uint32_t v) { return (v - 0x01010101u) & ~v; };
    const std::uint32_t vt = (t ^ pattern) | skipFirst, vm = (m ^ pattern) | skipFirst, vb = (b ^ pattern) | skipFirst;
    return ((marks(vt) | marks(vm) | marks(vb)) & 0x80808080u) != 0;
  }
};

// The labels of the 3x3 window around the colour pixel nearest (x, y), clamped to the image
// (a clamped neighbour repeats one already in the window): `test` on each, true if any.
// Colour pixels of ROI points are >= -0.5, so truncating x + 0.5 rounds to nearest.
template <typename Test>
bool anyLabelNear(const ImageView<const std::uint8_t>& map, float x, float y, Test test) {
  const int cu = static_cast<int>(x + 0.5f), cv = static_cast<int>(y + 0.5f);
  const int w1 = map.width - 1, h1 = map.height - 1;
  // Away from the border (nearly every point) the window needs no clamping, and each of its
  // rows is read as one word from the pixel left of it (so cu >= 2: that pixel is in the
  // image) to its right end, all three tested at once: nine label tests in a few word
  // operations, with the same answer (the tests are pure, so "any" is the same as stopping
  // at a hit).
  if (cu >= 2 && cu < w1 && cv >= 1 && cv < h1) {
    // The rows above and below are one stride from the middle one (one row address to form).
    const std::uint8_t* m = map.row(cv) + cu - 2;
    std::uint32_t top = 0, mid = 0, bottom = 0;
    std::memcpy(&top, m - map.strideBytes, sizeof top);
    std::memcpy(&mid, m, sizeof mid);
    std::memcpy(&bottom, m + map.strideBytes, sizeof bottom);
    return test.anyInRows(top, mid, bottom);
  }
  const int xc = cu < 0 ? 0 : (cu > w1 ? w1 : cu), yc = cv < 0 ? 0 : (cv > h1 ? h1 : cv);
  const int xl = xc > 0 ? xc - 1 : 0, xr = xc < w1 ? xc + 1 : w1;
  const int yt = yc > 0 ? yc - 1 : 0, yb = yc < h1 ? yc + 1 : h1;
  const std::uint8_t* rows[3] = {map.row(yt), map.row(yc), map.row(yb)};
  bool any = false;
  for (const std::uint8_t* r : rows) any = any || test(r[xl]) || test(r[xc]) || test(r[xr]);
  return any;
}

}  // namespace

const char* roiOutcomeName(RoiOutcome o) {
  switch (o) {
    case RoiOutcome::Confirmed: return "confirmed";
    case RoiOutcome::TooClose: return "too_close";
    case RoiOutcome::TooSmall: return "too_small";
    case RoiOutcome::NoDepth: return "no_depth";
    case RoiOutcome::NoGround: return "no_ground";
    case RoiOutcome::Rejected: return "rejected";
  }
  return "unknown";
}

Status GeometryStage::configure(const Config& config, const CameraCalibration& calib) {
  configured_ = false;
  centroidPending_ = false;
  CUBOID_TRY(config.validate());
  CUBOID_TRY(validateCalibration(calib));
  params_ = config.geometry;
  cosMaxTilt_ = std::cos(params_.maxTiltRad);
  maxPlanes_ = config.capacities.maxPlanes < 250 ? config.capacities.maxPlanes : 250;
  maxClusters_ = config.capacities.maxClusters;
  classes_.clear();
  for (const BrickClass& k : config.classes) classes_.push_back(ClassDims{k.lengthM, k.widthM, k.heightM});
  reg_.configure(calib);

  const auto roiCap = static_cast<std::size_t>(config.capacities.maxRoiPoints);
  points_.init(roiCap);
  cells_.init(roiCap);
  cellOf_.init(roiCap);
  colorPx_.init(roiCap);
  planeLabels_.init(roiCap);
  groundHeights_.init(roiCap);
  groups_.init(roiCap);
  candidates_.init(roiCap);
  heights_.init(roiCap);
  zs_.init(roiCap);
  clusterOf_.init(roiCap);
  order_.init(2 * roiCap);  // the clusters, then room for one joined pair (step 10f)
  pieces_.init(static_cast<std::size_t>(maxClusters_));
  // A cluster puts out at most two tops (a colour pair, step 10c'').
  tops_.init(2 * static_cast<std::size_t>(maxClusters_));
  cutNeighbours_.init(2 * static_cast<std::size_t>(maxClusters_));
  topSilhouettes_.init(4 * static_cast<std::size_t>(maxClusters_));
  clusterStart_.init(static_cast<std::size_t>(maxClusters_) + 1);
  cursor_.init(static_cast<std::size_t>(maxClusters_));
  clusterSize_.init(roiCap);  // cluster() numbers at most one cluster a point
  flat_.init(roiCap);
  groundXY_.init(roiCap);
  hull_.init(roiCap + 1);
  scratch_.init(roiCap);
  scratch2_.init(roiCap);
  levelHeights_.init(roiCap);
  levelHeights_.resize(roiCap);  // written through data() for the points of one cluster
  planes_.init(static_cast<std::size_t>(maxPlanes_));
  planeCentroids_.init(static_cast<std::size_t>(maxPlanes_));
  planeInliers_.init(static_cast<std::size_t>(maxPlanes_));
  clusterer_.configure(roiCap);
  colorFit_.configure(calib.color.width, calib.color.height);
  const auto depthWidth = static_cast<std::size_t>(calib.depth.width);
  for (std::vector<float>* row : {&rowX_, &rowY_, &rowZ_}) row->assign(depthWidth, 0.0f);
  rowCu_.assign(depthWidth, 0.0f);
  rowCols_.assign(depthWidth, 0.0f);
  rowSel_.assign(depthWidth, 0);
  rowCv_.assign(depthWidth, 0.0f);

  const int s = params_.groundSampleStride;
  const std::size_t frameCap = static_cast<std::size_t>((calib.depth.width + s - 1) / s) *
                               static_cast<std::size_t>((calib.depth.height + s - 1) / s);
  framePoints_.init(frameCap);
  frameLabels_.init(frameCap);
  frameScratch_.init(frameCap);
  noiseRms_ = params_.noiseRmsAt1mM;
  confirmRange_ = params_.maxConfirmRangeM;
  ransac_.configure(std::max(roiCap, frameCap));
  frameGroundValid_ = false;
  configured_ = true;
  return Status::ok();
}

const RoiDebug& GeometryStage::lastRoi() const {
  // The centroid's x and y are inspection data only: summed here when asked for, over the
  // ROI's points (kept until the next verify()) in the order and precision step 3 would
  // have used, so that the frame loop does not pay for them.
  if (centroidPending_) {
    double sumX = 0, sumY = 0;
    for (const Point3f& p : points_) {
      sumX += static_cast<double>(p.x);
      sumY += static_cast<double>(p.y);
    }
    const auto n = static_cast<double>(points_.size());
    debug_.centroid = Point3f{static_cast<float>(sumX / n), static_cast<float>(sumY / n), debug_.meanDepthM};
    centroidPending_ = false;
  }
  return debug_;
}

RansacParams GeometryStage::ransacParams() const {
  RansacParams r;
  r.maxIterations = params_.ransacMaxIterations;
  r.confidence = params_.ransacConfidence;
  r.minInliers = params_.minPlaneInliers;
  r.maxEvalPoints = params_.ransacEvalPoints;
  r.inlier.baseM = params_.planeDistanceM;
  r.inlier.rmsAt1mM = noiseRms_;
  r.inlier.sigmas = params_.noiseSigmas;
  r.inlier.maxM = params_.maxPlaneDistanceM;
  return r;
}

void GeometryStage::beginFrame(ImageView<const std::uint16_t> depth, FrameStats& stats) {
  frameGroundValid_ = false;
  frameGroundInliers_ = 0;
  noiseRms_ = params_.noiseRmsAt1mM;
  confirmRange_ = params_.maxConfirmRangeM;
  if (!configured_ || depth.empty() || depth.width != reg_.calibration().depth.width ||
      depth.height != reg_.calibration().depth.height)
    return;
  // Step 1: a sparse, even sample of the whole image; the ground is large, so every
  // 8th pixel still gives thousands of points at a fraction of the cost. Each row's points
  // in range go straight into the frame's points (DepthRegistration::deprojectRowInRange),
  // with the count and the limit in locals (the sizes set once): push() would check the
  // capacity every point (both vectors have the frame's capacity).
  const int s = params_.groundSampleStride;
  const int rowCount = s / 2 < depth.width ? (depth.width - s / 2 + s - 1) / s : 0;  // u = s/2, s/2 + s, ...
  const std::size_t cap = framePoints_.capacity() < frameLabels_.capacity() ? framePoints_.capacity()
                                                                            : frameLabels_.capacity();
  Point3f* const pts = framePoints_.data();
  const float maxDepth = params_.maxDepthM;
  std::size_t np = 0;
  for (int v = s / 2; v < depth.height && np < cap; v += s)
    np += reg_.deprojectRowInRange(depth.row(v), v, s / 2, s, rowCount, maxDepth, pts + np, cap - np);
  std::fill(frameLabels_.data(), frameLabels_.data() + np, kFree);
  framePoints_.resize(np);
  frameLabels_.resize(np);
  // Step 2: the largest plane. It must hold a fair share of the valid pixels (15%) to
  // count as the ground, else a small table top or wall patch could pose as it.
  SplitMix64 rng(mixSeed(params_.seed, 0xF4A3EULL));
  const PlaneFit fit = ransac_.fit(framePoints_.span(), frameLabels_.span(), kFree, 0, ransacParams(), rng);
  if (fit.status != PlaneFitStatus::Ok) return;
  if (static_cast<float>(fit.inliers) < 0.15f * static_cast<float>(framePoints_.size())) return;
  frameGround_ = fit.plane;
  frameGroundInliers_ = fit.inliers;
  frameGroundValid_ = true;
  measureNoise();
  if (noiseRms_ > params_.noiseRmsAt1mM) stats.add(Counter::NoisierDepth);
}

void GeometryStage::measureNoise() {
  // Step 3: every noise-dependent threshold assumes noiseRmsAt1mM * z^2. A camera, scene or
  // light can give more (a worse calibration, little texture, sun on the projector), and
  // then true tops fail the height and size tests and noisy tops pass as drifted ones. The
  // ground shows the noise actually present. A stereo depth error dz moves a point p along
  // its ray by (dz / z) p, which changes its distance to the plane n.x + d = 0 by
  // (dz / z) n.p = -dz d / z for a ground point (n.p = -d, d the camera's height). So each
  // ground point's residual r gives dz = r z / d, and r / (d z) estimates the RMS at 1 m,
  // robustly as 1.4826 x the median absolute value (the normal's MAD), over the points in
  // a band wide enough for three times the configured noise (bricks and boxes above the
  // ground are few, and near by far outside it). Only a larger value is used (an uneven
  // ground adds to the residuals too, and the configured value stays the floor), and only
  // when it exceeds the configured by a quarter: on the synthetic sets, whose noise the
  // default describes, the estimate spreads by +-10% from frame to frame, and a camera
  // that is configured right should get the same thresholds in every frame. It is capped
  // at maxNoiseGain times the configured.
  const float cfg = params_.noiseRmsAt1mM;
  const float height = frameGround_.d;
  if (!(params_.maxNoiseGain > 1) || !(height > 0.05f)) return;
  frameScratch_.clear();
  // An even subsample of about kNoiseSamples points: the median's relative error is then
  // about 1.25 / sqrt(n) = 4%, well inside the margin below, at a tenth of the cost.
  const std::size_t stride = framePoints_.size() / kNoiseSamples + 1;
  for (std::size_t i = 0; i < framePoints_.size(); i += stride) {
    const Point3f& p = framePoints_[i];
    const float dz = height * p.z;  // r = (depth error / z^2) * d z
    const float band = std::min(0.5f, params_.planeDistanceM + 3.0f * params_.noiseSigmas * cfg * dz);
    const float r = std::fabs(frameGround_.signedDistance(p));
    if (r < band) frameScratch_.push(r / dz);
  }
  const std::size_t n = frameScratch_.size();
  if (n < kNoiseSamples / 8) return;
  float* const b = frameScratch_.data();
  std::nth_element(b, b + n / 2, b + n);
  const float measured = 1.4826f * b[n / 2];
  if (measured > 1.25f * cfg) noiseRms_ = std::min(measured, params_.maxNoiseGain * cfg);
  // The noise grows with z^2, so it reaches the level of maxConfirmRangeM at a range
  // shorter by sqrt(noise ratio): beyond that, centres drift by more than 10 cm (with
  // twice the noise, 20-30 cm at 5-6 m), and tops are left as regions there.
  confirmRange_ = params_.maxConfirmRangeM * std::sqrt(cfg / noiseRms_);
}

bool GeometryStage::localGroundOffset(float meanZ, const ImageView<const std::uint8_t>& classMap, float* offset) {
  // Step 5a: a histogram of the heights over the frame ground, within the distance at
  // which a plane still counts as that ground (groundMatchM plus the noise at the ROI's
  // depth). The window of one plane-inlier width (the RANSAC threshold at that depth)
  // holding the most points is the local ground, and their mean height its offset. A
  // brick's top and sides also give heights, but the ground around a brick, seen through
  // the enlarged box, holds more points in one flat band than a top does within reach.
  const float reach = params_.groundMatchM + params_.noiseSigmas * sigmaAt(meanZ);
  const float window = ransacParams().inlier.thresholdAt(meanZ) * 2.0f;
  const float bin = std::max(0.0025f, 2.0f * reach / static_cast<float>(kGroundBins));
  const int bins = std::min(kGroundBins, static_cast<int>(std::ceil(2.0f * reach / bin)));
  const int span = std::max(1, static_cast<int>(std::lround(window / bin)));
  std::fill(groundHist_, groundHist_ + bins, 0);
  // With a class map, points of any brick colour (within a pixel, for the registration)
  // are no ground: far away their heights spread over the ground's band and would lift it.
  const CameraCalibration& calib = reg_.calibration();
  const bool useMap = !classMap.empty() && classMap.width == calib.color.width && classMap.height == calib.color.height;
  const std::size_t n = points_.size();
  // One pass: each point's height over the frame ground (kept in heights_ for step 7),
  // the heights of those that may be ground and may lie in the window chosen below (in
  // point order, for the mean), and the histogram of those in reach.
  // Written through raw pointers: push() would reload each vector's size and capacity every
  // point.
  heights_.resize(n);
  float* const hs = heights_.data();
  float* const groundH = groundHeights_.data();  // capacity maxRoiPoints >= n
  std::size_t groundCount = 0;
  const Point3f* const pts = points_.data();
  const Point2f* const px = colorPx_.data();
  const Plane ground = frameGround_;
  int* const hist = groundHist_;
  // A local copy of the view, for the same reason: through the reference its size, stride
  // and data would be reloaded for every look-up.
  const ImageView<const std::uint8_t> map = classMap;
  // `withMap` (known at compile time): whether there is a class map to look up, so that the
  // loop does not test it every point.
  const auto pass = [&](auto withMap) {
    constexpr bool kWithMap = decltype(withMap)::value;
    for (std::size_t i = 0; i < n; ++i) {
      const float h = ground.signedDistance(pts[i]);
      const bool inReach = h > -reach && h < reach;
      bool brick = false;
      // Only points within reach can be ground; the others skip the look-up.
      if (kWithMap && inReach) brick = anyLabelNear(map, px[i].x, px[i].y, AnyClass{});
      hs[i] = h;
      if (brick) continue;
      // The window [lo, hi) below lies in [-reach, reach): of the points out of reach only
      // those at exactly -reach can be in it (when it starts at bin 0), and they are kept.
      if (h >= -reach && h < reach) groundH[groundCount++] = h;
      if (!inReach) continue;
      const int b = static_cast<int>((h + reach) / bin);
      if (b >= 0 && b < bins) ++hist[b];
    }
  };
  if (useMap) {
    pass(std::true_type{});
  } else {
    pass(std::false_type{});
  }
  groundHeights_.resize(groundCount);
  // Sliding window over the bins; ties keep the lowest window (nearest the frame ground's
  // far side), so the choice is total and platform-independent.
  int best = -1, bestCount = 0, count = 0;
  for (int b = 0; b < bins; ++b) {
    count += groundHist_[b];
    if (b >= span) count -= groundHist_[b - span];
    if (b >= span - 1 && count > bestCount) {
      bestCount = count;
      best = b - span + 1;
    }
  }
  if (best < 0 || bestCount < params_.minPlaneInliers) return false;
  const float lo = -reach + static_cast<float>(best) * bin, hi = std::min(reach, lo + static_cast<float>(span) * bin);
  double sum = 0;
  int used = 0;
  for (std::size_t k = 0; k < groundCount; ++k) {
    const float h = groundH[k];
    if (h >= lo && h < hi) {
      sum += static_cast<double>(h);
      ++used;
    }
  }
  if (used < params_.minPlaneInliers) return false;
  *offset = static_cast<float>(sum / used);
  return true;
}

bool GeometryStage::chooseGround(Plane* ground, GroundSource* source) {
  if (planes_.empty()) return false;
  const float cosTilt = cosMaxTilt_;
  auto parallel = [cosTilt](const Plane& a, const Plane& b) {
    return std::fabs(a.n[0] * b.n[0] + a.n[1] * b.n[1] + a.n[2] * b.n[2]) >= cosTilt;
  };
  // No frame ground: brick tops are above the ground, i.e. nearer the camera along the
  // normal, so the ground is the farthest plane parallel to the largest one.
  std::size_t best = 0;
  for (std::size_t i = 1; i < planes_.size(); ++i) {
    if (parallel(planes_[i], planes_[0]) && planes_[i].d > planes_[best].d) best = i;
  }
  *ground = planes_[best];
  *source = GroundSource::Roi;
  return true;
}

RoiOutcome GeometryStage::verify(const RoiRequest& request, ImageView<const std::uint16_t> depth,
                                 FixedVector<Detection>& out, FrameStats& stats) {
  debug_ = RoiDebug{};
  centroidPending_ = false;
  groundXYReady_ = false;
  plateScans_ = 0;
  undersizedTop_ = false;
  stats.add(Counter::RoisProcessed);
  const CameraCalibration& calib = reg_.calibration();
  if (!configured_ || depth.empty() || depth.width != calib.depth.width || depth.height != calib.depth.height ||
      request.classId < 0 || static_cast<std::size_t>(request.classId) >= classes_.size())
    return RoiOutcome::NoDepth;
  const ClassDims& dims = classes_[static_cast<std::size_t>(request.classId)];

  // A colour pixel inside the colour box (pixel edges, so a one-pixel box still has area).
  const float roiX0 = static_cast<float>(request.colorRoi[0]) - 0.5f, roiX1 = static_cast<float>(request.colorRoi[2]) + 0.5f;
  const float roiY0 = static_cast<float>(request.colorRoi[1]) - 0.5f, roiY1 = static_cast<float>(request.colorRoi[3]) + 0.5f;
  auto inColorBox = [&](float cu, float cv) { return cu >= roiX0 && cu <= roiX1 && cv >= roiY0 && cv <= roiY1; };

  // Step 1: the depth pixels that can see the colour box at any depth in range (the
  // sensors are ~15 mm apart, so the box shifts with depth; D435.md sec. 6).
  PixelBox box = reg_.colorRoiToDepthBox(request.colorRoi, params_.minDepthM * 0.5f, params_.maxDepthM);
  if (box.empty()) {
    debug_.depthBox = box;
    return RoiOutcome::NoDepth;
  }
  // Step 1b: that box is wide (the shift between 0.15 m and 8 m is ~40 depth pixels), and
  // its cells outside the colour box would cost work and the point budget for nothing. A
  // coarse pass finds the depths actually seen through the colour box, and the box is
  // narrowed to those (+-5 %).
  {
    const long w0 = box.x1 - box.x0 + 1, h0 = box.y1 - box.y0 + 1;
    int coarse = 1;
    while ((w0 / coarse) * (h0 / coarse) > kProbeCells) ++coarse;
    float zLo = 1e9f, zHi = 0;
    const int u0 = box.x0 + coarse / 2;
    const int count = u0 <= box.x1 ? (box.x1 - u0) / coarse + 1 : 0;
    const DepthRegistration::RowOut mapped = rowOut();
    float* const cols = rowCols_.data();  // the grid's column terms, gathered once
    reg_.columnTerms(u0, coarse, count, cols);
    for (int v = box.y0 + coarse / 2; v <= box.y1; v += coarse) {
      const std::uint16_t* row = depth.row(v);
      reg_.mapRow(row, v, u0, coarse, count, mapped, cols);  // deprojectDepth + depthPointToColor, bit for bit
      for (int k = 0; k < count; ++k) {
        if (row[u0 + k * coarse] == 0) continue;
        const float z = mapped.z[k];
        if (!(z > 0) || z > params_.maxDepthM) continue;
        if (!inColorBox(mapped.cu[k], mapped.cv[k])) continue;
        zLo = std::min(zLo, z);
        zHi = std::max(zHi, z);
      }
    }
    if (zHi > 0) {
      // Too small for a top: a confirmed top lies wholly inside the colour box (step 10a),
      // and whatever its tilt it holds a segment of its width W parallel to the image
      // plane, at a depth of at most zHi. That segment spans at least W f / zHi pixels, so
      // the box's longer side is at least W f / (sqrt(2) zHi) (the segment diagonal). W is
      // taken at its smallest accepted value (the size tolerances of step 10c), so no top
      // that could pass is lost here; small colour specks near the camera skip the rest.
      const float minWidthM = dims.widthM * (1.0f - params_.sizeToleranceFrac) - params_.sizeToleranceM;
      const float boxPx = static_cast<float>(std::max(request.colorRoi[2] - request.colorRoi[0] + 1,
                                                      request.colorRoi[3] - request.colorRoi[1] + 1));
      const float focalPx = static_cast<float>(std::min(calib.color.fx, calib.color.fy));
      if (minWidthM > 0 && boxPx * zHi * 1.41421356f < minWidthM * focalPx) {
        debug_.depthBox = box;
        stats.add(Counter::TooSmallForDepth);
        return RoiOutcome::TooSmall;
      }
      const PixelBox tight = reg_.colorRoiToDepthBox(request.colorRoi, 0.95f * zLo, 1.05f * zHi);
      // A few pixels of slack keep cells outside the colour box around it, which the
      // partial-top test (step 10a) looks for.
      constexpr int kSlackPx = 4;
      if (!tight.empty()) {
        box.x0 = std::max(box.x0, tight.x0 - kSlackPx);
        box.y0 = std::max(box.y0, tight.y0 - kSlackPx);
        box.x1 = std::min(box.x1, tight.x1 + kSlackPx);
        box.y1 = std::min(box.y1, tight.y1 + kSlackPx);
      }
    }
  }
  debug_.depthBox = box;
  if (box.empty()) return RoiOutcome::NoDepth;

  // Step 2: the stride that keeps the grid near roiTargetPoints cells (and within the
  // capacity): the cost per ROI stays bounded however near the brick is.
  const long bw = box.x1 - box.x0 + 1, bh = box.y1 - box.y0 + 1;
  const long cap = static_cast<long>(std::min<std::size_t>(points_.capacity(), static_cast<std::size_t>(params_.roiTargetPoints)));
  int stride = std::max(1, params_.roiPointStride);
  while (((bw + stride - 1) / stride) * ((bh + stride - 1) / stride) > cap && stride < 64) ++stride;
  stride_ = stride;
  gridW_ = static_cast<int>((bw + stride - 1) / stride);
  gridH_ = static_cast<int>((bh + stride - 1) / stride);
  debug_.stride = stride;
  const std::size_t cellCount = static_cast<std::size_t>(gridW_) * static_cast<std::size_t>(gridH_);
  if (cellCount > cells_.capacity()) {
    stats.add(Counter::DroppedPoints, static_cast<std::uint32_t>(cellCount - cells_.capacity()));
  }

  // Step 3: collect points; each one must project into the colour box (exact registration:
  // depth point -> extrinsics -> colour intrinsics with distortion).
  // Written through raw pointers with the counts in locals (then the sizes set once):
  // push() would reload each vector's size and capacity every cell.
  double sumZ = 0;
  float minZ = params_.maxDepthM;
  std::size_t np = 0, nc = 0;
  {
    // Every point takes a cell, so np <= nc < cellCap <= the points' capacity at each new
    // point: it needs no capacity test of its own.
    const std::size_t cellCap = std::min(cells_.capacity(), points_.capacity());
    Point3f* const pts = points_.data();
    std::int32_t* const cellsOut = cells_.data();
    std::uint32_t* const cellOf = cellOf_.data();
    Point2f* const px = colorPx_.data();
    float* const zOf = zs_.data();
    const float maxDepth = params_.maxDepthM;
    const DepthRegistration::RowOut mapped = rowOut();  // a local copy: no member reloads per cell
    float* const cols = rowCols_.data();  // the grid's column terms, gathered once
    reg_.columnTerms(box.x0, stride, gridW_, cols);
    std::int32_t* const sel = rowSel_.data();
    // Locals: the int stores into the cells may alias the int members as far as the compiler
    // knows, which would reload them every cell.
    const int gridW = gridW_, gridH = gridH_, x0 = box.x0;
    // Two passes a row: the first sorts each cell into no depth, outside the colour box or a
    // point, and lists the points' columns; the second copies those points out in column
    // order (the same points in the same order as one pass, so the same sums). The first
    // sorts four cells a step in vector registers (the same comparisons lane by lane: a NaN
    // colour pixel fails them, as in inColorBox); one scalar loop over both spilled its
    // counts and reloaded its arrays and bounds every cell.
    const Float4 boxX0 = splat4(roiX0), boxX1 = splat4(roiX1), boxY0 = splat4(roiY0), boxY1 = splat4(roiY1);
    const Float4 zero4 = splat4(0.0f), maxDepth4 = splat4(maxDepth);
    const Int4 noDepth4 = splatInt4(PointGrid::kNoDepth), outside4 = splatInt4(PointGrid::kOutside);
    for (int gy = 0; gy < gridH && nc < cellCap; ++gy) {
      const int v = box.y0 + gy * stride;
      const std::uint16_t* row = depth.row(v);
      // The row's cells in one call: the same points and colour pixels as deprojectDepth and
      // depthPointToColor per cell, at a fraction of the cost (gridW_ <= the depth width).
      reg_.mapRow(row, v, x0, stride, gridW, mapped, cols);
      // The cells that fit the capacity (every cell before it is full is kept).
      const int cellsInRow = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(gridW), cellCap - nc));
      std::int32_t* const cellRow = cellsOut + nc;
      const std::uint16_t* const raw = row + x0;
      const float* const zs = mapped.z;
      const float* const cus = mapped.cu;
      const float* const cvs = mapped.cv;
      int found = 0;
      int gx = 0;
      for (; gx + 4 <= cellsInRow; gx += 4) {
        const std::uint16_t* const r = raw + gx * stride;
        const Int4 depth4{r[0], r[stride], r[2 * stride], r[3 * stride]};
        Float4 z, cu, cv;
        std::memcpy(&z, zs + gx, sizeof z);
        std::memcpy(&cu, cus + gx, sizeof cu);
        std::memcpy(&cv, cvs + gx, sizeof cv);
        const Int4 valid = depth4 != 0;
        const Int4 inBox = (cu >= boxX0) & (cu <= boxX1) & (cv >= boxY0) & (cv <= boxY1);
        const Int4 outside = valid & ~inBox;
        const Int4 point = valid & inBox & (z > zero4) & (z <= maxDepth4);
        // Point cells hold 0 until the second pass gives them their index.
        const Int4 cell = (outside & outside4) | (~(outside | point) & noDepth4);
        std::memcpy(cellRow + gx, &cell, sizeof cell);
        for (int i = 0; i < 4; ++i) {
          sel[found] = gx + i;
          found -= point[i];  // a lane's mask is -1 or 0
        }
      }
      for (; gx < cellsInRow; ++gx) {
        std::int32_t cell = PointGrid::kNoDepth;
        if (raw[gx * stride] != 0) {
          const float z = zs[gx];
          if (!inColorBox(cus[gx], cvs[gx])) {
            cell = PointGrid::kOutside;
          } else if (z > 0 && z <= maxDepth) {
            cell = 0;
            sel[found++] = gx;
          }
        }
        cellRow[gx] = cell;
      }
      for (int k = 0; k < found; ++k) {
        const int c = sel[k];
        const float z = zs[c];
        cellRow[c] = static_cast<std::int32_t>(np);
        pts[np] = Point3f{mapped.x[c], mapped.y[c], z};
        zOf[np] = z;
        cellOf[np] = static_cast<std::uint32_t>(nc + static_cast<std::size_t>(c));
        px[np] = Point2f{cus[c], cvs[c]};
        ++np;
        sumZ += static_cast<double>(z);
        minZ = std::min(minZ, z);
      }
      nc += static_cast<std::size_t>(cellsInRow);
    }
  }
  points_.resize(np);
  cells_.resize(nc);
  cellOf_.resize(np);
  colorPx_.resize(np);
  zs_.resize(np);
  const std::size_t n = points_.size();
  debug_.points = static_cast<int>(n);
  stats.add(Counter::PointsUsed, static_cast<std::uint32_t>(n));
  const std::size_t minPoints = static_cast<std::size_t>(std::max(params_.minPlaneInliers, params_.minClusterPoints));
  if (n < minPoints || n < 3) return RoiOutcome::NoDepth;
  const auto meanZ = static_cast<float>(sumZ / static_cast<double>(n));
  debug_.meanDepthM = meanZ;
  centroidPending_ = true;  // its x and y: see lastRoi()

  // Step 4: too close for a trustworthy top (the D435 minimum range is ~0.3 m at 848x480).
  if (meanZ < params_.minDepthM) {
    stats.add(Counter::TooClose);
    return RoiOutcome::TooClose;
  }
  // Step 4b: wholly beyond the confirm range. A cluster's range is at least its mean depth,
  // so where the nearest point lies beyond confirmRange_ every cluster would be rejected at
  // step 10a' (range): the ROI stays a region without the ground and cluster work.
  if (minZ > confirmRange_) {
    stats.add(Counter::FarRois);
    return RoiOutcome::Rejected;
  }

  // Step 5: the ground. With a frame ground, the ground seen locally is the frame's plane
  // at a local height: the densest band of the points' heights over the frame ground
  // (step 5a). Only without one are planes extracted by repeated RANSAC, largest first
  // (step 5b), and the ground chosen among them.
  planes_.clear();
  planeCentroids_.clear();
  planeInliers_.clear();
  GroundSource source = GroundSource::None;
  float frameOffset = 0;  // with a frame ground: heights_ holds heights over it (step 5a)
  if (frameGroundValid_) {
    float offset = 0;
    if (localGroundOffset(meanZ, request.classMap, &offset)) {
      frameOffset = offset;
      ground_ = frameGround_;
      ground_.d -= offset;
      source = GroundSource::Roi;
      stats.add(Counter::PlanesFound);
    } else {
      ground_ = frameGround_;
      source = GroundSource::Frame;
      stats.add(Counter::FrameGroundFallback);
    }
    debug_.planes = source == GroundSource::Roi ? 1 : 0;
  } else {
    planeLabels_.clear();
    for (std::size_t i = 0; i < n; ++i) planeLabels_.push(kFree);
    // The seed mixes in the ROI so that the result of one ROI does not depend on which
    // ROIs came before it.
    const std::uint64_t salt = (static_cast<std::uint64_t>(request.colorRoi[0]) << 48) ^
                               (static_cast<std::uint64_t>(request.colorRoi[1]) << 32) ^
                               (static_cast<std::uint64_t>(request.colorRoi[2]) << 16) ^
                               static_cast<std::uint64_t>(request.colorRoi[3]) ^
                               (static_cast<std::uint64_t>(request.classId) << 56);
    SplitMix64 rng(mixSeed(params_.seed, salt));
    const RansacParams rp = ransacParams();
    std::size_t freeLeft = n;
    while (freeLeft >= static_cast<std::size_t>(params_.minPlaneInliers)) {
      if (planes_.full()) {
        stats.add(Counter::PlaneCapacityReached);
        break;
      }
      const PlaneFit fit = ransac_.fit(points_.span(), planeLabels_.span(), kFree,
                                       static_cast<std::uint8_t>(planes_.size()), rp, rng);
      if (fit.status != PlaneFitStatus::Ok) break;
      planes_.push(fit.plane);
      planeCentroids_.push(fit.centroid);
      planeInliers_.push(fit.inliers);
      freeLeft -= static_cast<std::size_t>(fit.inliers);
      stats.add(Counter::PlanesFound);
    }
    debug_.planes = static_cast<int>(planes_.size());
    if (!chooseGround(&ground_, &source)) {
      stats.add(Counter::NoGround);
      return RoiOutcome::NoGround;
    }
  }
  debug_.groundSource = source;
  debug_.ground = ground_;
  // Ground basis: e1 = camera x axis projected into the plane, e2 = n x e1 (yaw is measured
  // from e1 towards e2). Falls back to the camera y axis when x is nearly the normal.
  {
    const float* nn = ground_.n;
    float ax = 1 - nn[0] * nn[0], ay = -nn[0] * nn[1], az = -nn[0] * nn[2];
    float len = std::sqrt(ax * ax + ay * ay + az * az);
    if (len < 0.1f) {
      ax = -nn[1] * nn[0];
      ay = 1 - nn[1] * nn[1];
      az = -nn[1] * nn[2];
      len = std::sqrt(ax * ax + ay * ay + az * az);
    }
    e1_[0] = ax / len;
    e1_[1] = ay / len;
    e1_[2] = az / len;
    e2_[0] = nn[1] * e1_[2] - nn[2] * e1_[1];
    e2_[1] = nn[2] * e1_[0] - nn[0] * e1_[2];
    e2_[2] = nn[0] * e1_[1] - nn[1] * e1_[0];
  }

  // Step 7: top-face candidates: points whose height above the ground is near k*h for a
  // stack level k, within [k*h - heightTol - noise, k*h + base + noise]. Side faces pass
  // only near their top edge, and being vertical they project onto the top's outline.
  // With a class map, a point must also have the class's colour (within 1 px, for the
  // registration error), which drops other-colour clusters and splits touching bricks.
  const ImageView<const std::uint8_t>& cmap = request.classMap;
  const bool useMap = !cmap.empty() && cmap.width == calib.color.width && cmap.height == calib.color.height;
  const auto want = static_cast<std::uint8_t>(request.classId + 1);
  if (!frameGroundValid_) {
    heights_.resize(n);
    for (std::size_t i = 0; i < n; ++i) heights_[i] = ground_.signedDistance(points_[i]);
  }
  // Sized once and written through a raw pointer, with the parameters in locals: the byte
  // stores may alias anything, which would reload every member each point.
  groups_.resize(n);
  std::size_t candidates = 0;
  std::uint32_t* const cand = candidates_.data();  // capacity maxRoiPoints >= n
  {
    std::uint8_t* const grp = groups_.data();
    float* const hs = heights_.data();
    const Point3f* const pts = points_.data();
    const Point2f* const px = colorPx_.data();
    const float brickH = dims.heightM, below = params_.heightToleranceM, over = params_.planeDistanceM;
    const float sigmas = params_.noiseSigmas, rms = noiseRms_;
    const int levels = params_.maxStackLevels;
    const bool overFrame = frameGroundValid_;
    const ImageView<const std::uint8_t> map = cmap;  // a local copy: no reloads per look-up
    // A point of the group still needs the class near its colour pixel.
    const auto keep = [&](std::size_t i, bool inBand) {
      const bool group = inBand && (!useMap || anyLabelNear(map, px[i].x, px[i].y, ClassIs{want}));
      grp[i] = group ? 1 : 0;
      cand[candidates] = static_cast<std::uint32_t>(i);  // kept only when in the group
      candidates += group ? 1 : 0;
    };
    // Four points a step in vector registers (the scalar loop's float operations lane by
    // lane, so the same heights and verdicts; the depths come from zs_, contiguous). Most
    // points lie in no level's band: the group bytes of the four are cleared with one store,
    // and only the lanes in a band go on to the look-up. The last few take the scalar loop.
    const float* const zs = zs_.data();
    const Float4 offset4 = splat4(frameOffset), brickH4 = splat4(brickH), half4 = splat4(0.5f);
    const Float4 below4 = splat4(below), over4 = splat4(over), sigmas4 = splat4(sigmas), rms4 = splat4(rms);
    const Int4 one4 = splatInt4(1), levels4 = splatInt4(levels);
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4) {
      Float4 h, z;
      std::memcpy(&h, hs + i, sizeof h);
      std::memcpy(&z, zs + i, sizeof z);
      if (overFrame) {
        h = h - offset4;
        std::memcpy(hs + i, &h, sizeof h);
      }
      const Int4 k = __builtin_convertvector(h / brickH4 + half4, Int4);  // truncated, as static_cast
      const Float4 noise = sigmas4 * (rms4 * z * z);
      const Float4 kh = __builtin_convertvector(k, Float4) * brickH4;
      const Int4 inBand = (k >= one4) & (k <= levels4) & (h >= kh - below4 - noise) & (h <= kh + over4 + noise);
      // The lanes in a band as bits 0 .. 3, visited in order (so the candidates stay in point
      // order); the others are no candidates.
      const Int4 lanes = inBand & Int4{1, 2, 4, 8};
      auto bits = static_cast<unsigned>(lanes[0] | lanes[1] | lanes[2] | lanes[3]);
      std::memset(grp + i, 0, 4);
      for (; bits != 0; bits &= bits - 1) keep(i + static_cast<std::size_t>(__builtin_ctz(bits)), true);
    }
    for (; i < n; ++i) {
      const Point3f& p = pts[i];
      // Over the frame ground, the local ground lies frameOffset higher (0 without one).
      if (overFrame) hs[i] -= frameOffset;
      const float h = hs[i];
      bool inBand = false;
      // Nearest level; negative heights truncate to 0 and are dropped with it.
      const auto k = static_cast<int>(h / brickH + 0.5f);
      if (k >= 1 && k <= levels) {
        const float noise = sigmas * (rms * p.z * p.z);  // noiseSigmas * sigmaAt(z)
        const float kh = static_cast<float>(k) * brickH;
        // One group for all levels: far away the noise spreads one top over two levels,
        // and splitting it by level would fragment it. Tops of different levels are still
        // kept apart by the 3-D distance test; each cluster's level comes from its median.
        inBand = h >= kh - below - noise && h <= kh + over + noise;
      }
      keep(i, inBand);
    }
  }
  // Clusters are made of these points only, and step 10 tests none below minClusterPoints:
  // with fewer in all, the ROI ends here as it would after steps 8 to 10 (a flat plate or a
  // ground patch of a brick's colour, most of a distractor-heavy frame's ROIs).
  if (candidates < static_cast<std::size_t>(params_.minClusterPoints)) return RoiOutcome::Rejected;

  // Step 8: Euclidean clustering on the grid. The neighbour distance grows with the
  // sample spacing (stride * z / f, up to 2.2x for slanted views) and the noise.
  PointGrid grid;
  grid.width = gridW_;
  grid.height = gridH_;
  grid.cells = Span<const std::int32_t>(cells_.data(), cells_.size());
  grid.points = points_.span();
  grid.cellOf = Span<const std::uint32_t>(cellOf_.data(), cellOf_.size());
  if (cells_.size() < cellCount) grid.height = static_cast<int>(cells_.size()) / gridW_;
  ClusterParams cp;
  cp.radiusCells = 1;
  cp.toleranceM = params_.clusterToleranceM;
  cp.perMeterM = 2.2f * static_cast<float>(stride) / static_cast<float>(calib.depth.fx);
  cp.perMeter2M = 1.42f * params_.noiseSigmas * noiseRms_;
  // Sized only: cluster() starts by setting every label to -1.
  clusterOf_.resize(n);
  const int clusters = clusterer_.cluster(grid, groups_.span(), cp, clusterOf_.span(),
                                          Span<const std::uint32_t>(candidates_.data(), candidates));

  // Step 9: group the points by cluster (counting sort, O(n)); clusters beyond the
  // capacity are counted and skipped. Clusters under minClusterPoints are never tested
  // (step 10), and noise leaves many such specks around a far top, so only the others count
  // against the capacity: they are renumbered 0 .. kept - 1 in their order, the specks -1.
  clusterSize_.clear();
  for (int c = 0; c < clusters; ++c) clusterSize_.push(0);
  for (std::size_t k = 0; k < candidates; ++k) {
    const std::int32_t c = clusterOf_[cand[k]];
    if (c >= 0) ++clusterSize_[static_cast<std::size_t>(c)];
  }
  int kept = 0;
  std::uint32_t dropped = 0;
  for (int c = 0; c < clusters; ++c) {
    std::int32_t& slot = clusterSize_[static_cast<std::size_t>(c)];  // its size, then its new number
    if (slot < params_.minClusterPoints) {
      slot = -1;
    } else if (kept < maxClusters_) {
      slot = kept++;
    } else {
      slot = -1;
      ++dropped;
    }
  }
  if (dropped > 0) stats.add(Counter::DroppedClusters, dropped);
  for (std::size_t k = 0; k < candidates; ++k) {
    std::int32_t& c = clusterOf_[cand[k]];
    if (c >= 0) c = clusterSize_[static_cast<std::size_t>(c)];
  }
  // Only the candidates of step 7 carry a cluster (cluster() labels every other point -1),
  // so both passes run over their list, which is in point order.
  clusterStart_.clear();
  for (int c = 0; c <= kept; ++c) clusterStart_.push(0);
  for (std::size_t k = 0; k < candidates; ++k) {
    const std::int32_t c = clusterOf_[cand[k]];
    if (c >= 0 && c < kept) ++clusterStart_[static_cast<std::size_t>(c) + 1];
  }
  for (int c = 0; c < kept; ++c) clusterStart_[static_cast<std::size_t>(c) + 1] += clusterStart_[static_cast<std::size_t>(c)];
  // Sized only: the loop below writes entries 0 .. clusterStart_[kept] - 1, and nothing
  // reads past them (the clusters' ranges; joined pieces are copied to the tail).
  order_.resize(n);
  cursor_.clear();
  for (int c = 0; c < kept; ++c) cursor_.push(clusterStart_[static_cast<std::size_t>(c)]);
  for (std::size_t k = 0; k < candidates; ++k) {
    const std::uint32_t i = cand[k];
    const std::int32_t c = clusterOf_[i];
    if (c < 0 || c >= kept) continue;
    order_[cursor_[static_cast<std::size_t>(c)]++] = i;
  }

  // Step 10: the brick-top test of every cluster large enough; those that fail are kept
  // as possible pieces of a top cut by a plate (step 10f).
  bool confirmed = false;
  pieces_.clear();
  tops_.clear();
  cutNeighbours_.clear();
  const std::size_t outBegin = out.size();
  for (int c = 0; c < kept; ++c) {
    const std::size_t b = clusterStart_[static_cast<std::size_t>(c)], e = clusterStart_[static_cast<std::size_t>(c) + 1];
    if (e - b < static_cast<std::size_t>(params_.minClusterPoints)) continue;
    if (!testCluster(request, b, e, ClusterKind::Whole, out, stats, &confirmed) && params_.maxPlateGapM > 0)
      pieces_.push(Piece{static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(e), c, {0, 0}, {0, 0}, {0, 0}, 0});
  }
  if (pieces_.size() >= 2) joinPieces(request, dims, n, out, stats, &confirmed);
  if (confirmed) dropUnexplained(request, outBegin, out, stats, &confirmed);
  return confirmed ? RoiOutcome::Confirmed : RoiOutcome::Rejected;
}

void GeometryStage::dropUnexplained(const RoiRequest& request, std::size_t outBegin, FixedVector<Detection>& out,
                                    FrameStats& stats, bool* confirmed) {
  // Step 10i: where one brick's box is posed on the colour mask (step 10g), the colour should
  // end where the box does. Pixels of the class in the band around its silhouette that no
  // other top of the ROI explains (their silhouettes, grown by the band) say the object is
  // larger than one brick: a 0.45 x 0.3 x 0.12 m box, a 0.25 m cube, or two red bricks side
  // by side (0.4 x 0.3 m) taken as one top at their seam, 6-9 cm from either. Such a top is
  // not confirmed. Judged once every top of the ROI is known, so a neighbour found later
  // explains its side too, as does a brick whose cluster was rejected as cut by the box or
  // the image (a green brick at 2.8 m beside one its box took in part of was dropped).
  bool judged = false;
  for (const TopBox& t : tops_) judged = judged || t.judged;
  if (!judged) return;
  // Every top's silhouette, grown by the band, once: each explains the others' bands.
  topSilhouettes_.clear();
  const double colorFx = reg_.calibration().color.fx;
  const int bandPx = scaledPx(kUnexplainedBandPx, colorFx);
  for (const TopBox& t : tops_) topSilhouettes_.push(SilhouetteFit::grownSilhouette(reg_, t.box, t.pose, bandPx));
  for (const TopBox& t : cutNeighbours_)
    topSilhouettes_.push(SilhouetteFit::grownSilhouette(reg_, t.box, t.pose, bandPx));
  const auto label = static_cast<std::uint8_t>(request.classId + 1);
  const auto fx = static_cast<float>(colorFx);
  bool any = false;
  for (std::size_t t = 0; t < tops_.size(); ++t) {
    if (!tops_[t].judged) continue;
    const PairBand b = SilhouetteFit::bandUnexplained(request.classMap, label, topSilhouettes_.data(),
                                                      topSilhouettes_.size(), t);
    if (!(static_cast<float>(b.unexplained) > kMaxUnexplainedSpill * static_cast<float>(b.band))) continue;
    // The far ring lies kFarRingM out (at the top's depth), counted only where the band
    // would drop the top: a box or a pair that the colour shows larger than a brick has
    // ended there, the ground has not. Where it holds the class as well, the ground reads as
    // the class (sand as orange under a warm white balance): the colour cannot tell where
    // the object ends, and nothing is judged.
    const BoxOnPlane& box = tops_[t].box;
    const BoxPose& pose = tops_[t].pose;
    const float z = pose.a * box.e1[2] + pose.b * box.e2[2] + (box.topM - box.d) * box.n[2];
    const int farPx = z > 0.1f ? std::min(scaledPx(kMaxFarRingPx, colorFx), static_cast<int>(kFarRingM * fx / z + 0.5f)) : 0;
    bool groundOfClass = false;
    if (farPx > bandPx) {
      const PairBand far = SilhouetteFit::bandUnexplained(request.classMap, label, topSilhouettes_.data(),
                                                          topSilhouettes_.size(), t, farPx);
      groundOfClass = far.band > 0 && static_cast<float>(far.unexplained) > kMaxUnexplainedSpill *
                                                                               static_cast<float>(far.band);
    }
    tops_[t].dropped = !groundOfClass;
    any = any || tops_[t].dropped;
  }
  if (!any) return;
  // Compacts out[outBegin..] in order (tops_ lists them by index, ascending).
  std::size_t w = outBegin, t = 0;
  for (std::size_t i = outBegin; i < out.size(); ++i) {
    while (t < tops_.size() && tops_[t].index < i) ++t;
    if (t < tops_.size() && tops_[t].index == i && tops_[t].dropped) {
      stats.add(Counter::RejectedSpill);
      continue;
    }
    out[w++] = out[i];
  }
  out.truncate(w);
  *confirmed = w > outBegin;
}

void GeometryStage::joinPieces(const RoiRequest& request, const ClassDims& dims, std::size_t n,
                               FixedVector<Detection>& out, FrameStats& stats, bool* confirmed) {
  // Step 10f: a plate across the top's whole width that is not the brick's colour (a white
  // magnet plate, ../shared/BRICKS.md) leaves no top candidates there (step 7 wants the
  // class colour), so the top comes as two clusters with the plate's length between them,
  // each too small to pass. Two failed clusters whose ground outlines' bounding boxes are
  // at most maxPlateGapM apart are tested once more as one cluster, with every test of a
  // whole top (the joined outline must be one brick: its size, area, height and tilt).
  // The gap itself must be mostly at the top's height (a plate on the top, not ground
  // between two bricks whose inner pieces would make a brick just as well).
  // A piece joins at most one pair; pairs are tried in cluster order (deterministic).
  for (Piece& pc : pieces_) {
    pc.lo[0] = pc.lo[1] = 1e30f;
    pc.hi[0] = pc.hi[1] = -1e30f;
    double sa = 0, sb = 0, sh = 0;
    for (std::uint32_t k = pc.begin; k < pc.end; ++k) {
      const std::uint32_t i = order_[k];
      const Point3f& p = points_[i];
      const float a = dot3(e1_, p), b = dot3(e2_, p);
      pc.lo[0] = std::min(pc.lo[0], a);
      pc.hi[0] = std::max(pc.hi[0], a);
      pc.lo[1] = std::min(pc.lo[1], b);
      pc.hi[1] = std::max(pc.hi[1], b);
      sa += static_cast<double>(a);
      sb += static_cast<double>(b);
      sh += static_cast<double>(heights_[i]);
    }
    const double cnt = static_cast<double>(pc.end - pc.begin);
    pc.mean[0] = static_cast<float>(sa / cnt);
    pc.mean[1] = static_cast<float>(sb / cnt);
    pc.meanH = static_cast<float>(sh / cnt);
  }
  const float maxGap2 = params_.maxPlateGapM * params_.maxPlateGapM;
  const std::size_t tail = order_.size();  // joined pairs go after the clusters
  const std::size_t np = pieces_.size();
  for (std::size_t i = 0; i < np; ++i) {
    for (std::size_t j = i + 1; j < np && pieces_[i].end > pieces_[i].begin; ++j) {
      const Piece &a = pieces_[i], &b = pieces_[j];
      if (b.end == b.begin) continue;  // already joined
      float gap2 = 0;
      for (int axis = 0; axis < 2; ++axis) {
        const float d = std::max(0.0f, std::max(a.lo[axis] - b.hi[axis], b.lo[axis] - a.hi[axis]));
        gap2 += d * d;
      }
      if (gap2 > maxGap2 || !plateBetween(a, b, dims, n)) continue;
      const std::size_t na = a.end - a.begin, nb = b.end - b.begin;
      if (!order_.resize(tail + na + nb)) break;  // capacity 2 x maxRoiPoints >= clusters + one pair
      std::uint32_t* const dst = order_.data() + tail;
      std::copy(order_.data() + a.begin, order_.data() + a.end, dst);
      std::copy(order_.data() + b.begin, order_.data() + b.end, dst + na);
      stats.add(Counter::JoinedPieces);
      if (testCluster(request, tail, tail + na + nb, ClusterKind::Joined, out, stats, confirmed)) {
        pieces_[i].end = pieces_[i].begin;
        pieces_[j].end = pieces_[j].begin;
      }
    }
  }
  order_.resize(tail);
}

bool GeometryStage::plateBetween(const Piece& a, const Piece& b, const ClassDims& dims, std::size_t n) {
  // The gap: along the line through the pieces' centres (u), between the near ends of the
  // two pieces, and across it within a quarter of the narrower piece's width of the
  // pieces' middle line. Of the ROI's other points there, at least half must lie at the
  // pieces' top height (the plate). Fewer than 3 points there (a narrow gap, or no depth)
  // say nothing either way, and the joined outline alone decides.
  float ux = b.mean[0] - a.mean[0], uy = b.mean[1] - a.mean[1];
  const float len = std::sqrt(ux * ux + uy * uy);
  if (!(len > 1e-4f)) return false;
  ux /= len;
  uy /= len;
  // Extents along and across u, from the pieces' points.
  float lo[2] = {1e30f, 1e30f}, hi[2] = {-1e30f, -1e30f}, crossLo[2] = {1e30f, 1e30f}, crossHi[2] = {-1e30f, -1e30f};
  const Piece* both[2] = {&a, &b};
  for (int s = 0; s < 2; ++s) {
    for (std::uint32_t k = both[s]->begin; k < both[s]->end; ++k) {
      const Point3f& p = points_[order_[k]];
      const float x = dot3(e1_, p), y = dot3(e2_, p);
      const float along = x * ux + y * uy, across = -x * uy + y * ux;
      lo[s] = std::min(lo[s], along);
      hi[s] = std::max(hi[s], along);
      crossLo[s] = std::min(crossLo[s], across);
      crossHi[s] = std::max(crossHi[s], across);
    }
  }
  const float g0 = hi[0], g1 = lo[1];  // a lies before b along u
  if (!(g1 > g0)) return true;  // no gap between them along u
  const float mid = 0.25f * (crossLo[0] + crossHi[0] + crossLo[1] + crossHi[1]);
  const float halfCross = 0.25f * std::min(crossHi[0] - crossLo[0], crossHi[1] - crossLo[1]);
  const auto level = static_cast<int>(0.5f * (a.meanH + b.meanH) / dims.heightM + 0.5f);
  const float kh = static_cast<float>(level) * dims.heightM;
  // Every point's ground coordinates are the same in each pass of the ROI (each pair of
  // pieces scans all the points): from its second pass on, they are kept and read back.
  if (!groundXYReady_ && plateScans_ > 0) {
    Point2f* const g = groundXY_.data();  // capacity maxRoiPoints >= n
    for (std::size_t i = 0; i < n; ++i) g[i] = Point2f{dot3(e1_, points_[i]), dot3(e2_, points_[i])};
    groundXYReady_ = true;
  }
  ++plateScans_;
  int inGap = 0, atTop = 0;
  const auto scan = [&](auto groundOf) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::int32_t c = clusterOf_[i];
      if (c == a.cluster || c == b.cluster) continue;
      const Point3f& p = points_[i];
      const Point2f q = groundOf(i, p);
      const float along = q.x * ux + q.y * uy, across = -q.x * uy + q.y * ux;
      if (along < g0 || along > g1 || std::fabs(across - mid) > halfCross) continue;
      ++inGap;
      const float noise = params_.noiseSigmas * sigmaAt(p.z);
      const float h = heights_[i];
      if (h >= kh - params_.heightToleranceM - noise && h <= kh + params_.planeDistanceM + noise) ++atTop;
    }
  };
  if (groundXYReady_) {
    const Point2f* const groundXY = groundXY_.data();
    scan([groundXY](std::size_t i, const Point3f&) { return groundXY[i]; });
  } else {
    scan([this](std::size_t, const Point3f& p) { return Point2f{dot3(e1_, p), dot3(e2_, p)}; });
  }
  return inGap < 3 || 2 * atTop >= inGap;
}

bool GeometryStage::testCluster(const RoiRequest& request, std::size_t begin, std::size_t end, ClusterKind kind,
                                FixedVector<Detection>& out, FrameStats& stats, bool* confirmed) {
  const CameraCalibration& calib = reg_.calibration();
  const ClassDims& dims = classes_[static_cast<std::size_t>(request.classId)];
  const std::size_t count = end - begin;
  stats.add(Counter::Clusters);
  const int slot = debug_.clustersTested < RoiDebug::kMaxClusters ? debug_.clustersTested : -1;
  ++debug_.clustersTested;
  auto verdict = [&](ClusterVerdict v) {
    if (slot >= 0) debug_.verdicts[slot] = v;
  };

  double sumX = 0, sumY = 0, sumZ = 0;
  for (std::size_t k = begin; k < end; ++k) {
    const std::uint32_t i = order_[k];
    sumX += static_cast<double>(points_[i].x);
    sumY += static_cast<double>(points_[i].y);
    sumZ += static_cast<double>(points_[i].z);
  }
  const auto zc = static_cast<float>(sumZ / static_cast<double>(count));
  const float sigma = sigmaAt(zc);

  // Step 10b: heights. The median is robust to the side-face points near the top edge;
  // its noise shrinks with sqrt(n) only for white noise, so a quarter sigma stays for the
  // spatially correlated part of stereo error.
  scratch_.clear();
  for (std::size_t k = begin; k < end; ++k) scratch_.push(heights_[order_[k]]);
  float* hb = scratch_.data();
  std::nth_element(hb, hb + count / 2, hb + count);
  const float medianH = hb[count / 2];
  // The stack level nearest the median (1 .. maxStackLevels).
  int level = static_cast<int>(medianH / dims.heightM + 0.5f);
  level = std::max(1, std::min(level, params_.maxStackLevels));
  const float kh = static_cast<float>(level) * dims.heightM;
  const float medSpread = params_.noiseSigmas * sigma / std::sqrt(static_cast<float>(count));  // white part
  const float medNoise = medSpread + 0.25f * sigma;
  // Steps 10a, 10c and 10d judge the top by its points near the top's height (within half
  // the height tolerance and their own noise below the median), or by all of them where
  // fewer than minClusterPoints are.
  const float nearTopH = medianH - 0.5f * params_.heightToleranceM;
  auto nearTop = [&](std::uint32_t i) { return heights_[i] >= nearTopH - sigmaAt(points_[i].z); };
  std::size_t nearTopCount = 0;
  for (std::size_t k = begin; k < end; ++k) nearTopCount += nearTop(order_[k]) ? 1 : 0;
  const bool allPoints = nearTopCount < static_cast<std::size_t>(params_.minClusterPoints);
  auto ofTop = [&](std::uint32_t i) { return allPoints || nearTop(i); };

  // Step 10a: a top cut by the ROI or image border is not fully seen; its rectangle and
  // centre would drift, so it is rejected (the detector reports it as a region). Only the
  // points near the top's height count (those of the outline, step 10c): the side faces
  // below a fully seen top may well run out of an oblique view's image.
  bool partial = false;
  {
    const float margin = static_cast<float>(params_.edgeMarginPx);
    const float cw = static_cast<float>(calib.color.width - 1) - margin;
    const float ch = static_cast<float>(calib.color.height - 1) - margin;
    // A point within the margin of the image's border, or beside a cell outside the colour
    // box, says the top may go on beyond what is seen. One exception: the image's border on
    // the side where "down" runs out of the image (the bottom, for a camera looking down).
    // There a whole top's near side face runs out of the image below it, and the upper band
    // of that face passes the near-top test (within half the height tolerance plus a sigma
    // of the top: 5 cm at 3 m), so a top whose near edge comes within a few pixels of the
    // bottom had points at the border too. Such points only count: the top is partial when
    // they are more than kImageSideFrac of the cells across a brick's width (a top cut by
    // that border has a row of them the width of the cut). Any other side (the colour box's
    // border inside the image, or an image border that "down" does not cross: a top's far
    // edge meets the image's top with no side face between) makes it partial at once, as
    // before. The side is the colour box's side nearest the point's own pixel (a cell
    // outside the box has none).
    const float roiX0 = static_cast<float>(request.colorRoi[0]), roiY0 = static_cast<float>(request.colorRoi[1]);
    const float roiX1 = static_cast<float>(request.colorRoi[2]), roiY1 = static_cast<float>(request.colorRoi[3]);
    const bool imageSide[4] = {request.colorRoi[0] <= 0, request.colorRoi[1] <= 0,
                               request.colorRoi[2] >= calib.color.width - 1, request.colorRoi[3] >= calib.color.height - 1};
    // The side of the image the point is nearest to, given that it is at the image's border
    // (-1: a side of the box inside the image).
    const auto imageSideOf = [&](const Point2f& px) {
      const float d[4] = {px.x - roiX0, px.y - roiY0, roiX1 - px.x, roiY1 - px.y};
      int side = 0;
      for (int k = 1; k < 4; ++k)
        if (d[k] < d[side]) side = k;
      return imageSide[side] ? side : -1;
    };
    // Whether "down" from point i runs out of the image through `side`.
    const auto downRunsOut = [&](std::uint32_t i, int side) {
      const Point3f& p = points_[i];
      const Point3f below{p.x - dims.heightM * ground_.n[0], p.y - dims.heightM * ground_.n[1],
                          p.z - dims.heightM * ground_.n[2]};
      float bu = 0, bv = 0;
      reg_.depthPointToColor(below, &bu, &bv);
      const float du = bu - colorPx_[i].x, dv = bv - colorPx_[i].y;
      const float outwards[4] = {-du, -dv, du, dv};  // through the left, top, right, bottom side
      return outwards[side] > 0;
    };
    int atImageSide = 0;
    for (std::size_t k = begin; k < end; ++k) {
      const std::uint32_t i = order_[k];
      if (!ofTop(i)) continue;
      const Point2f& px = colorPx_[i];
      const int cell = static_cast<int>(cellOf_[i]);
      const int gx = cell % gridW_, gy = cell / gridW_;
      const std::int32_t* const c = cells_.data() + cell;
      const auto w = static_cast<std::ptrdiff_t>(gridW_);
      // Off the grid: partial.
      if (gx == 0 || gx + 1 >= gridW_ || gy == 0 || gy + 1 >= gridH_) {
        partial = true;
        break;
      }
      // Within the margin of the image's border, or beside a cell outside the colour box.
      const bool atMargin = px.x < margin || px.y < margin || px.x > cw || px.y > ch;
      const bool besideOutside = c[-1] == PointGrid::kOutside || c[1] == PointGrid::kOutside ||
                                 c[-w] == PointGrid::kOutside || c[w] == PointGrid::kOutside;
      if (!atMargin && !besideOutside) continue;
      // Once one point makes the top partial, the rest need no look.
      const int side = imageSideOf(px);
      if (side < 0 || !downRunsOut(i, side)) {
        partial = true;
        break;
      }
      ++atImageSide;
    }
    const float widthCells = dims.widthM * static_cast<float>(calib.depth.fx) / (zc * static_cast<float>(stride_));
    if (static_cast<float>(atImageSide) > kImageSideFrac * widthCells) partial = true;
  }

  // Step 10c: outline in the ground plane. The minimum-area rectangle of the convex hull
  // gives the orientation; its extents come from quantiles of the points along those
  // axes, because noise along the viewing ray pushes a few points outwards and the hull
  // follows every one of them. For a uniformly sampled side of length s the q-quantiles
  // lie q*s inside, so (Q(1-q) - Q(q)) / (1 - 2q) is the length, and their midpoint the
  // centre (symmetric, so perspective density changes hardly move it).
  // Only points near the top's height enter the outline: side-face points low in the
  // height band survive the band test only when noise moved them up, which is also
  // towards the camera, i.e. outwards; they would widen the outline of slanted views.
  flat_.clear();
  for (std::size_t k = begin; k < end; ++k) {
    const std::uint32_t i = order_[k];
    const Point3f& p = points_[i];
    if (ofTop(i)) flat_.push(Point2f{dot3(e1_, p), dot3(e2_, p)});
  }
  const std::size_t fn = flat_.size();
  // convexHull sorts flat_ in place; the quantiles below do not need the original order.
  const std::size_t hn = convexHull(flat_.span(), Span<Point2f>(hull_.data(), hull_.capacity()));
  OrientedRect rect;
  bool silhouette = false;
  float outline[2] = {0, 0};  // the outline's centre in ground coordinates (e1, e2)
  const bool haveRect = minAreaRect(Span<const Point2f>(hull_.data(), hn), &rect);
  const float hullArea = polygonArea(Span<const Point2f>(hull_.data(), hn));
  if (haveRect) {
    const float ux = std::cos(rect.angleRad), uy = std::sin(rect.angleRad);
    const float q = std::max(kOutlineQuantile, 2.0f / static_cast<float>(fn));
    float ext[2][2];
    for (int axis = 0; axis < 2; ++axis) {
      scratch_.clear();
      for (const Point2f& p : flat_) scratch_.push(axis == 0 ? p.x * ux + p.y * uy : -p.x * uy + p.y * ux);
      quantilePair(scratch_.data(), fn, q, &ext[axis][0], &ext[axis][1]);
    }
    const float scale = 1.0f / (1.0f - 2.0f * q);
    const float mu = 0.5f * (ext[0][0] + ext[0][1]), mv = 0.5f * (ext[1][0] + ext[1][1]);
    // Depth noise moves a point along its viewing ray c / c.z, so along a ground axis a the
    // outline is blurred by sigma * |c.a| / c.z; each edge's quantile sits that much out.
    float blur[2] = {0, 0};
    {
      // The sum of the cluster's points: sumX, sumY, sumZ above (the same sums in the same order).
      const Point3f c{static_cast<float>(sumX), static_cast<float>(sumY), static_cast<float>(sumZ)};
      for (int axis = 0; axis < 2; ++axis) {
        const float au = axis == 0 ? ux : -uy, av = axis == 0 ? uy : ux;
        const float along = std::fabs(au * dot3(e1_, c) + av * dot3(e2_, c)) / c.z;
        blur[axis] = 2.0f * kEdgeBlurSigmas * sigma * along;
      }
    }
    rect.lengthM = std::max(0.0f, (ext[0][1] - ext[0][0]) * scale - blur[0]);
    rect.widthM = std::max(0.0f, (ext[1][1] - ext[1][0]) * scale - blur[1]);
    rect.cx = mu * ux - mv * uy;
    rect.cy = mu * uy + mv * ux;
    outline[0] = rect.cx;
    outline[1] = rect.cy;
    // Far away the noise band admits the visible side faces as well (they are the brick's
    // colour, and depth no longer tells them from the top), and they lie on the camera's
    // side of the top: the outline's midpoint then drifts towards the camera by a growing
    // share of the range. The whole silhouette of a box, though, is centred on the image of
    // the box's centre (a box is point-symmetric, and over a brick's extent the view is
    // nearly affine), so there the centre comes from the points' viewing rays met with the
    // plane half a brick below the top, and the depth noise leaves it alone.
    silhouette = params_.noiseSigmas * sigma > params_.silhouetteNoiseRatio * dims.heightM;
    if (silhouette) {
      const float mid = kh - 0.5f * dims.heightM;
      scratch_.clear();
      scratch2_.clear();
      for (std::size_t k = begin; k < end; ++k) {
        const Point3f& p = points_[order_[k]];
        // The ray through p is p / p.z; it meets {x : n.x + d = mid} at t (p / p.z).
        const float den = (ground_.n[0] * p.x + ground_.n[1] * p.y + ground_.n[2] * p.z) / p.z;
        if (!(std::fabs(den) > 1e-6f)) continue;
        const float t = (mid - ground_.d) / den / p.z;
        const Point3f r{t * p.x, t * p.y, t * p.z};
        const float a = dot3(e1_, r), b = dot3(e2_, r);
        scratch_.push(a * ux + b * uy);
        scratch2_.push(-a * uy + b * ux);
      }
      const std::size_t sn = scratch_.size();
      if (sn >= static_cast<std::size_t>(params_.minClusterPoints)) {
        float m[2];
        for (int axis = 0; axis < 2; ++axis) {
          float vlo = 0, vhi = 0;
          quantilePair(axis == 0 ? scratch_.data() : scratch2_.data(), sn, q, &vlo, &vhi);
          m[axis] = 0.5f * (vlo + vhi);
        }
        rect.cx = m[0] * ux - m[1] * uy;
        rect.cy = m[0] * uy + m[1] * ux;
      } else {
        silhouette = false;
      }
    }
    // The hull's long side can be the noise-inflated one; after the correction the
    // length is again the longer extent.
    if (rect.widthM > rect.lengthM) {
      std::swap(rect.lengthM, rect.widthM);
      rect.angleRad = wrapAxisAngle(rect.angleRad + 1.5707963f);
    }
  }
  // Samples sit on a grid of spacing g, so the outermost ones lie about g/2 inside each
  // edge: add g to the measured extents (and g/2 x perimeter to the hull area).
  const float g = static_cast<float>(stride_) * zc / static_cast<float>(calib.depth.fx);
  const float lengthM = rect.lengthM + g, widthM = rect.widthM + g;
  const float area = hullArea + g * (rect.lengthM + rect.widthM) + g * g;
  // The rectangle's length axis (ca, sa) and width axis (-sa, ca), final from here on.
  const float ca = std::cos(rect.angleRad), sa = std::sin(rect.angleRad);
  if (slot >= 0) {
    debug_.lengthM[slot] = lengthM;
    debug_.widthM[slot] = widthM;
    debug_.heightM[slot] = medianH;
  }
  const auto rejectPartial = [&] {
    if ((kind == ClusterKind::CutStrip || kind == ClusterKind::Whole) && haveRect)
      cutNeighbours_.push(TopBox{brickBox(dims, kh), BoxPose{rect.cx, rect.cy, rect.angleRad}, false, false, 0});
    // Cut by the box's border at a top's height: possibly a piece of a top that continues
    // beyond the box (see lastRoiHadUndersizedTop()).
    if (kind == ClusterKind::Whole && std::fabs(medianH - kh) <= params_.heightToleranceM + medNoise) undersizedTop_ = true;
    stats.add(Counter::RejectedPartial);
    verdict(ClusterVerdict::Partial);
    return false;
  };
  // A cut cluster larger than a brick may be a whole brick beside one that runs out of the
  // box or the image: it goes on to be cut into strips (step 10c', below).
  const bool partialSplit = partial && kind == ClusterKind::Whole && params_.maxSplitBricks > 1 && !silhouette;
  if (partial && !partialSplit) return rejectPartial();
  // Beyond maxConfirmRangeM (scaled for a noisier frame, see confirmRange_) the depth
  // noise is several brick heights and a centre is no
  // longer good to 10 cm: the top stays an unconfirmed region.
  const double rangeD = [&] {
    const double n = static_cast<double>(count);
    const double mx = sumX / n, my = sumY / n, mz = sumZ / n;
    return std::sqrt(mx * mx + my * my + mz * mz);
  }();
  const auto range = static_cast<float>(rangeD);
  {
    if (rangeD > static_cast<double>(confirmRange_)) {
      if (partialSplit) return rejectPartial();
      stats.add(Counter::RejectedRange);
      verdict(ClusterVerdict::Range);
      return false;
    }
  }
  // Above the level the allowance is smaller while the noise band is narrower than a brick:
  // there a top's median is, if anything, low (the band reaches further below the level
  // than above it), and a quarter sigma above would pass the 0.25 m cube as a 0.2 m brick
  // at 3-4.5 m. Farther out side faces and noise make the median a weaker measure, and the
  // quarter sigma stays.
  const float upBias = params_.noiseSigmas * sigma < dims.heightM ? 0.1f : 0.25f;
  const float medNoiseUp = medSpread + upBias * sigma;
  // Step 10b': the top's own points. The side faces in the cluster pull its median down:
  // a box taller than a brick (the 0.25 m cube, 5 cm higher, at 3.5-5 m) passes above, and
  // a brick stacked on a longer one, whose band then also holds the base's exposed top and
  // both bricks' upper side faces, falls below. The side faces are vertical, so in the
  // ground plane they lie on the outline, and a side point that noise moved up moved
  // towards the camera, i.e. out of the outline: the inner half of the rectangle (along
  // both axes) holds top points, and only those that noise moved down. Their median is
  // that of the top's noise cut below at the band's lower end (the level's, and half a
  // brick for the first level), which lies above the top by cutMedian sigma; a brick's top
  // differs from that by no more than the median's noise, as above. Fewer than
  // minClusterPoints inside (a plate across the middle, a small top near the camera): no
  // evidence, and the cluster's median alone decides.
  bool innerValid = false;
  float innerMedian = 0, innerExpected = 0, innerSpread = 0;
  // Whether point p lies over the inner half of the rectangle (along both axes).
  const auto overInnerHalf = [&, halfL = 0.25f * lengthM, halfW = 0.25f * widthM](const Point3f& p) {
    const float a = dot3(e1_, p) - outline[0], b = dot3(e2_, p) - outline[1];
    return std::fabs(a * ca + b * sa) < halfL && std::fabs(-a * sa + b * ca) < halfW;
  };
  if (haveRect && sigma > 0) {
    scratch_.clear();
    for (std::size_t k = begin; k < end; ++k) {
      const std::uint32_t i = order_[k];
      if (overInnerHalf(points_[i])) scratch_.push(heights_[i]);
    }
    const std::size_t ni = scratch_.size();
    if (ni >= static_cast<std::size_t>(params_.minClusterPoints)) {
      float* const ib = scratch_.data();
      std::nth_element(ib, ib + ni / 2, ib + ni);
      float lo = kh - params_.heightToleranceM - params_.noiseSigmas * sigma;
      if (level == 1) lo = std::max(lo, 0.5f * dims.heightM);
      innerValid = true;
      innerMedian = ib[ni / 2];
      innerExpected = kh + cutMedian((lo - kh) / sigma) * sigma;
      innerSpread = params_.noiseSigmas * sigma / std::sqrt(static_cast<float>(ni));
    }
  }
  // Low: the cluster's median, or else the top's own (a stacked brick's sides pull the
  // former down). High: both, each within its own noise.
  const bool lowOk = medianH >= kh - params_.heightToleranceM - medNoise ||
                     (innerValid && innerMedian >= innerExpected - params_.heightToleranceM - innerSpread - 0.25f * sigma);
  bool highOk = medianH <= kh + params_.planeDistanceM + medNoiseUp &&
                (!innerValid || innerMedian <= innerExpected + params_.planeDistanceM + innerSpread + upBias * sigma);
  // Step 10b'''': near by the band above the level is narrow, and a box a little taller than
  // a brick (the 0.25 m cube at 1.7 m: its top 5 cm, 4.5 sigma, above a brick's) leaves most
  // of its top above it: the cluster is its lower tail and the side faces' upper band, whose
  // median is a brick's. All of the ROI's points over the inner half of the rectangle, from
  // half a brick below the level to half a brick above, tell: more than kMaxAboveBandFrac of
  // them above the band is a top higher than the class's. Only where the band ends at least
  // a sigma below halfway to the next level (nearer than about 3 m for 0.2 m bricks); a
  // brick stacked across the top lies beyond halfway, its side faces thin in the ground plane.
  const float bandTop = kh + params_.planeDistanceM + params_.noiseSigmas * sigma;
  if (highOk && haveRect && sigma > 0 && bandTop + sigma <= kh + 0.5f * dims.heightM) {
    const float lo = kh - 0.5f * dims.heightM, hi = kh + 0.5f * dims.heightM;
    std::size_t inner = 0, above = 0;
    for (std::size_t i = 0; i < points_.size(); ++i) {
      const float h = heights_[i];
      if (!(h >= lo && h <= hi) || !overInnerHalf(points_[i])) continue;
      ++inner;
      above += h > bandTop ? 1 : 0;
    }
    if (inner >= static_cast<std::size_t>(params_.minClusterPoints) &&
        static_cast<float>(above) > kMaxAboveBandFrac * static_cast<float>(inner))
      highOk = false;
  }
  if (!lowOk || !highOk) {
    if (partialSplit) return rejectPartial();
    stats.add(Counter::RejectedHeight);
    verdict(ClusterVerdict::Height);
    // Step 10b''': one cluster over two levels. Every height from the first level's band up
    // is some level's band (step 7), so a brick on the ground touching one stacked beside
    // it (or a stacked top and the side faces below it) can come as one cluster whose
    // median lies between the levels (0.27 m for a 0.2 m and a 0.4 m top). Where the noise
    // is well under half a brick, each point's nearest level splits it, and each level's
    // points are tested as a cluster of their own (once: not split by level again).
    if (kind == ClusterKind::Whole) return splitByLevel(request, begin, end, dims, sigma, zc, out, stats, confirmed);
    return false;
  }
  // Noise along the viewing ray spreads points sideways: the quantile extents grow by
  // about one sigma, the hull area by noiseSigmas sigma on every side.
  // A strip cut from a larger cluster (step 10c') must fit the brick twice as tightly: the
  // cut itself is a guess, and a wrong one leaves an outline that is only nearly a brick.
  // Two joined pieces (step 10f) must be a brick's length to the same half tolerance; their
  // width is that of each piece, measured like any top's.
  const float tightL = kind != ClusterKind::Whole ? 0.5f : 1.0f;
  const float tightW = kind == ClusterKind::Strip || kind == ClusterKind::CutStrip ? 0.5f : 1.0f;
  const float inflateL = tightL * sigma, inflateW = tightW * sigma;
  const float inflate = inflateW;  // a strip's other side (step 10c'): Whole and Strip only
  const float hullInflate = params_.noiseSigmas * sigma;
  // (g is already in the measurement; adding it here again would only widen the gate.)
  const float tolL = tightL * (params_.sizeToleranceFrac * dims.lengthM + params_.sizeToleranceM);
  const float tolW = tightW * (params_.sizeToleranceFrac * dims.widthM + params_.sizeToleranceM);
  // A side shorter than the class's is either a smaller brick or a top partly hidden (under
  // a brick stacked across it, behind a taller one), and then its outline's centre is off
  // by half the shortfall. The relative tolerance alone admits that for a long class (an
  // orange top 0.35 m short, 17 cm off), so a side may fall short by at most twice
  // maxCentreShiftM, plus one sigma for the noise of the quantile extents (as above).
  // A strip of a cut cluster may be cut as well, by a brick of another colour over it: it may
  // fall short by half as much.
  const float shortScale = kind == ClusterKind::CutStrip ? 0.5f : 1.0f;
  const float shortL = shortScale * std::min(tolL, 2.0f * params_.maxCentreShiftM + sigma);
  const float shortW = shortScale * std::min(tolW, 2.0f * params_.maxCentreShiftM + sigma);
  const bool allowSplit = (kind == ClusterKind::Whole || kind == ClusterKind::Level) && params_.maxSplitBricks > 1;
  const bool lengthFits = haveRect && lengthM >= dims.lengthM - shortL && lengthM <= dims.lengthM + tolL + inflateL;
  const bool widthFits = haveRect && widthM >= dims.widthM - shortW && widthM <= dims.widthM + tolW + inflateW;
  // Step 10c': bricks laid side by side (or end to end) touch within the clustering
  // distance and come as one cluster, whole multiples of a brick wide (or long). Such a
  // cluster is cut into that many equal strips, and each strip must pass every test on
  // its own, so a wrong-size box still fails (its strips are not brick tops). True when
  // one of them gave a detection.
  const int partsGuess = std::max(1, static_cast<int>(std::lround(area / (dims.lengthM * dims.widthM))));
  const auto cutIntoStrips = [&](ClusterKind stripKind) {
    // Only where depth still tells a top from its sides: in the silhouette regime a cut
    // through noisy outlines is a guess, and a wrong-size box's strips may pass as bricks.
    // Above the first level that regime starts sooner: once the noise band spans a brick's
    // height it takes in the level below as well (on the ground, only ground lies below),
    // and the square top of a 0.4 m cube of a brick's colour, two widths wide and within
    // the noise as long as a green or red brick, was cut into two such bricks at 5.2-5.9 m.
    const bool bandSpansLevel = level >= 2 && params_.noiseSigmas * sigma > dims.heightM;
    if (!(allowSplit && haveRect && (partsGuess >= 2 || stripKind == ClusterKind::CutStrip) && !silhouette &&
          !bandSpansLevel))
      return false;
    // The outline's lower edges along the length (ca, sa) and width (-sa, ca) axes.
    const float loL = outline[0] * ca + outline[1] * sa - 0.5f * lengthM;
    const float loW = -outline[0] * sa + outline[1] * ca - 0.5f * widthM;
    // The outline's area must be that many bricks' as well (within half the area
    // tolerance); a blob of grass or a large plate is not.
    const float nominalArea = dims.lengthM * dims.widthM;
    auto areaFits = [&](int parts) {
      const float lo = static_cast<float>(parts) * nominalArea * (1 - 0.5f * params_.areaToleranceFrac);
      const float hi = static_cast<float>(parts) * nominalArea * (1 + 0.5f * params_.areaToleranceFrac) +
                       2.0f * params_.noiseSigmas * sigma * (lengthM + widthM);
      return area >= lo && area <= hi;
    };
    // And the cut side must be within 10% of that many bricks (a 1.5-brick box is not
    // two), noise or not: beyond that a box of another size is as likely as the bricks.
    // The outline, with the grid spacing and the quantiles' noise in it, errs long: two
    // oranges side by side, shifted along each other, were 0.444 m across at 2.6 m (11%
    // over). Where the other side is at least a brick long the cut side may be up to 15%
    // over; a box shorter than a brick that way (0.45 x 0.2 m, for two red bricks side by
    // side) keeps to 10%.
    auto multipleFits = [&](float measured, int parts, float brick, bool otherFull) {
      const float nominal = static_cast<float>(parts) * brick;
      return measured >= 0.9f * nominal && measured <= (otherFull ? 1.15f : 1.1f) * nominal;
    };
    // Try both rectangle axes as the cut direction: bricks side by side are m widths
    // across and a brick long the other way (shifted against each other by up to about
    // half a length), bricks end to end are m lengths along and a width across.
    const float axes[2][2] = {{ca, sa}, {-sa, ca}};
    const float extent[2] = {lengthM, widthM}, lowEdge[2] = {loL, loW};
    for (int axis = 0; axis < 2; ++axis) {
      const float e = extent[axis], other = extent[1 - axis];
      for (int sideBySide = 1; sideBySide >= 0; --sideBySide) {
        const float brick = sideBySide ? dims.widthM : dims.lengthM;
        const float otherBrick = sideBySide ? dims.lengthM : dims.widthM;
        const float otherTol = sideBySide ? tolL : tolW;
        const float otherMax = (sideBySide ? 1.6f * otherBrick : otherBrick) + otherTol + inflate;
        const int parts = static_cast<int>(std::lround(e / brick));
        if (parts < 2 || parts > params_.maxSplitBricks || !areaFits(parts) ||
            !multipleFits(e, parts, brick, other >= otherBrick) || other < otherBrick - otherTol || other > otherMax)
          continue;
        if (splitCluster(request, begin, end, axes[axis][0], axes[axis][1], lowEdge[axis],
                         e / static_cast<float>(parts), parts, stripKind, out, stats, confirmed))
          return true;
      }
    }
    return false;
  };
  // A cut cluster (partialSplit) that is not one brick's size may hold a whole one beside
  // the cut one: only its strips can be tops, and whatever they fail it stays partial.
  if (partialSplit) {
    if (!(lengthFits && widthFits) && cutIntoStrips(ClusterKind::CutStrip)) return true;
    return rejectPartial();
  }
  // Step 10c''': far away the noise band takes in the upper part of a long brick's side
  // face, and noise spreads it: an orange top's outline came out 0.37-0.41 m wide at
  // 4.5-5.7 m. Where the length fits and the width is under two and a half bricks', the
  // colour decides: the class's box posed on the mask from the outline must hold the class
  // (kMinSingleAgreement of its pixels) and the band around it must be nearly free of it
  // (at most kMaxSingleSpill): the colour ends where one brick does, so the outline's width
  // is the depth's error (two touching bricks leave the class in the band). On any level:
  // a top wider than one brick (a 0.4 m cube's) leaves the class in the band as well.
  // That fit, from the outline, is the one step 10g starts with: kept for it.
  bool sizedByColour = false;
  BoxPose sizedPose{rect.cx, rect.cy, rect.angleRad};
  SilhouetteScore sizedScore;
  // An outline nearly as wide as it is long does not tell the brick's yaw (a red top widened
  // by noise to 0.35 x 0.35 m at 4 m came out 45 degrees off), and the fit turns the box by
  // kMaxYawChangeRad at most: then it starts from the outline's diagonals and its other axis
  // as well, and the first start that fits decides.
  if (kind == ClusterKind::Whole && lengthFits && !widthFits && widthM > dims.widthM &&
      widthM <= 2.5f * dims.widthM && range >= params_.colorFitMinRangeM && params_.colorFitMaxShiftM > 0 &&
      !request.classMap.empty()) {
    const bool yawUnknown = widthM >= kSquareOutlineRatio * lengthM;
    constexpr float kStartYaws[4] = {0.0f, 0.78539816f, -0.78539816f, 1.5707963f};
    for (int start = 0; start < (yawUnknown ? 4 : 1) && !sizedByColour; ++start) {
      sizedPose = BoxPose{rect.cx, rect.cy, rect.angleRad + kStartYaws[start]};
      sizedByColour =
          colorFit_.fit(reg_, request.classMap, static_cast<std::uint8_t>(request.classId + 1), brickBox(dims, kh),
                        params_.colorFitMaxShiftM, &sizedPose, &sizedScore) &&
          sizedScore.band > 0 &&
          static_cast<float>(sizedScore.matched) >= kMinSingleAgreement * static_cast<float>(sizedScore.inside) &&
          static_cast<float>(sizedScore.bandMatched) <= kMaxSingleSpill * static_cast<float>(sizedScore.band);
    }
  }
  if (!sizedByColour && (!lengthFits || !widthFits)) {
    // Step 10c'': where the colour fit works (colorFitMinRangeM on), two touching bricks are
    // told apart by colour first (splitByColour): there depth noise nears a brick's width,
    // and a cut through the outline may find one of the two or neither. Only on the ground:
    // from the image alone, two bricks side by side on a second level look much like the
    // top half of a box twice their height (a 0.4 m green cube in `hard`).
    if (allowSplit && haveRect && partsGuess >= 2 && level == 1 && range >= params_.colorFitMinRangeM &&
        splitByColour(request, dims, kh, outline, rect.angleRad, ca, sa, lengthM, widthM, medianH, sigma, out, stats,
                      confirmed))
      return true;
    if (cutIntoStrips(ClusterKind::Strip)) return true;
    // A top-height cluster with a side shorter than the brick's may be one piece of a top
    // cut by a plate (for a red brick the pieces are a width long and under half a width wide).
    if (kind == ClusterKind::Whole && (!haveRect || lengthM < dims.lengthM - shortL || widthM < dims.widthM - shortW))
      undersizedTop_ = true;
    stats.add(Counter::RejectedArea);
    verdict(ClusterVerdict::Size);
    return false;
  }
  const float nominal = dims.lengthM * dims.widthM;
  const float areaHi = nominal * (1 + params_.areaToleranceFrac) + 2.0f * hullInflate * (dims.lengthM + dims.widthM);
  if (!sizedByColour && (area < nominal * (1 - params_.areaToleranceFrac) || area > areaHi)) {
    if (kind == ClusterKind::Whole && area < nominal) undersizedTop_ = true;
    stats.add(Counter::RejectedArea);
    verdict(ClusterVerdict::Area);
    return false;
  }

  // Step 10d: the surface must be parallel to the ground (the top face is; a tilted board
  // of the right colour is not). Noise over half the width limits how well the tilt is
  // known, so that uncertainty widens the limit. The plane is fitted to the points near the
  // top's height, as the outline is (step 10c): a brick stacked on one of its colour is one
  // cluster with the upper side face of the brick below, in the first level's band, and
  // seen from the side those points, a vertical strip, outnumbered the top's and turned
  // the fit by 57-84 degrees.
  {
    ScatterSum sum;
    for (std::size_t k = begin; k < end; ++k) {
      if (ofTop(order_[k])) sum.add(points_[order_[k]]);
    }
    Plane top;
    // Only where the noise is small against the face: otherwise the anisotropic noise
    // along the rays tilts the fitted normal itself, and the test would only cost recall.
    const bool reliable = params_.noiseSigmas * sigma < 0.25f * widthM;
    if (reliable && sum.solve(&top, nullptr)) {
      const float slack = std::atan2(params_.noiseSigmas * sigma, 0.5f * widthM);
      if (top.angleTo(ground_) > params_.maxTiltRad + slack) {
        stats.add(Counter::RejectedTilt);
        verdict(ClusterVerdict::Tilt);
        return false;
      }
    }
  }

  // Step 10g: far away a top's outline in depth is good to several centimetres, its colour
  // mask to about one: the brick's box, on the top's plane at its level, is posed so that its
  // image covers the class's mask best (SilhouetteFit), starting from the depth outline and
  // within colorFitMaxShiftM of it.
  float fitCa = ca, fitSa = sa;
  bool colorFitted = false;
  if (params_.colorFitMaxShiftM > 0 && !request.classMap.empty() && range >= params_.colorFitMinRangeM) {
    const BoxOnPlane box = brickBox(dims, kh);
    BoxPose pose = sizedByColour ? sizedPose : BoxPose{rect.cx, rect.cy, rect.angleRad};
    SilhouetteScore fitScore = sizedScore;
    const auto label = static_cast<std::uint8_t>(request.classId + 1);
    // A top split by level (step 10b''') lies over or under bricks of its own colour: the
    // class is on more than one side of it, and the fit may slide onto them (a red top over
    // two red bricks at 4.7 m was fitted 13.5 cm across, onto them). It corrects the depth
    // outline by up to kLevelFitShiftM only.
    const bool levelTop = kind == ClusterKind::Level;
    const float reach = levelTop ? std::min(kLevelFitShiftM, params_.colorFitMaxShiftM) : params_.colorFitMaxShiftM;
    // A top sized by colour (step 10c''') was fitted from this start already.
    const bool fitted = sizedByColour || colorFit_.fit(reg_, request.classMap, label, box, reach, &pose, &fitScore);
    // A fit that ended at its reach was held back there (the depth outline of a far top can
    // be further off, its side faces and noise pulling it towards the camera): it goes on
    // once more from where it stopped, within the same reach again (not a top split by level).
    const float da = pose.a - rect.cx, db = pose.b - rect.cy;
    const float atReach = params_.colorFitMaxShiftM - kReachMarginM;
    if (fitted && !levelTop && da * da + db * db >= atReach * atReach) {
      BoxPose further = pose;
      SilhouetteScore furtherScore;
      if (colorFit_.fit(reg_, request.classMap, label, box, params_.colorFitMaxShiftM, &further, &furtherScore) &&
          furtherScore.agreement() >= kMinFitAgreement) {
        pose = further;
        fitScore = furtherScore;
      }
    }
    const bool heldByBand = fitScore.band == 0 || static_cast<float>(fitScore.bandMatched) <
                                                       kMaxFitSpill * static_cast<float>(fitScore.band);
    // Step 10c'' after all: far away the size tolerances, which grow with the noise, admit
    // two touching bricks of one colour as one top (two red bricks side by side at 5-6 m came
    // to 0.41-0.44 x 0.35-0.36 m), whose band then holds the other brick, so step 10i dropped
    // the top and both bricks were lost. A first-level cluster of two bricks' area or more
    // whose fit as one brick leaves more than kMaxUnexplainedSpill of its band the class is
    // tried as a colour pair (not one that its colour fit sized as one, step 10c''').
    if (fitted && kind == ClusterKind::Whole && allowSplit && haveRect && partsGuess >= 2 && level == 1 &&
        !sizedByColour && fitScore.band > 0 &&
        static_cast<float>(fitScore.bandMatched) > kMaxUnexplainedSpill * static_cast<float>(fitScore.band) &&
        splitByColour(request, dims, kh, outline, rect.angleRad, ca, sa, lengthM, widthM, medianH, sigma, out, stats,
                      confirmed))
      return true;
    // Where depth saw the whole length, it places the brick along it too: a fit that slides
    // further than half the outline's shortfall plus the noise is following the class's
    // colour onto the ground (sand under a warm white balance read as orange beyond an
    // orange brick's end), and the depth outline stands.
    const float along = (pose.a - rect.cx) * ca + (pose.b - rect.cy) * sa;
    const float alongMax = kAlongSlackM + 0.5f * std::max(0.0f, dims.lengthM - lengthM) + 2.0f * sigma;
    const bool heldAlong = !lengthFits || std::fabs(along) <= alongMax;
    if (fitted && fitScore.agreement() >= kMinFitAgreement && heldByBand && heldAlong) {
      rect.cx = pose.a;
      rect.cy = pose.b;
      rect.angleRad = wrapAxisAngle(pose.yawRad);
      fitCa = std::cos(rect.angleRad);
      fitSa = std::sin(rect.angleRad);
      colorFitted = true;
      if (slot >= 0) debug_.colorFit[slot] = fitScore;
    }
    // A top that passed the size test by its colour fit alone (step 10c''') has no size
    // without it.
    if (sizedByColour && !colorFitted) {
      stats.add(Counter::RejectedArea);
      verdict(ClusterVerdict::Size);
      return false;
    }
  }
  // A strip of a cut cluster (see partialSplit) is a guess where depth alone cannot place
  // the brick beside the cut one: far enough for the colour fit, that fit must hold it.
  if (kind == ClusterKind::CutStrip && range >= params_.colorFitMinRangeM && !colorFitted) return rejectPartial();
  // Step 10b'': a low box under the top's band. The band of a first-level top reaches down
  // to half a brick only (step 7), and far away the noise is near that, so a box lower than
  // a brick (0.12 m for 0.2, at 4-5 m) keeps only its upper points and its medians come out
  // near a brick's. The colour fit's rectangle is good to a centimetre or two: the inner half
  // of it holds the top's own points, and taken from all the ROI's points down to three
  // quarters of a brick below the level (none of the ground there: the top hides it), their
  // median is the top's, cut only that far below. It must not lie lower than the level by
  // more than its noise. The low side alone: a brick stacked across the top raises it.
  if (colorFitted && sigma > 0 && lowTopPoints(dims, kh, rect.cx, rect.cy, fitCa, fitSa, sigma)) {
    stats.add(Counter::RejectedHeight);
    verdict(ClusterVerdict::Height);
    return false;
  }
  // Step 10h: the colour fit's top must be seen. Pixels of another class count nothing in
  // the fit (a brick in front may hide part of this one), so where a brick of another
  // colour touches or hides this one the fit may slide or turn onto it: a green top was
  // turned across its blue neighbour, another was posed behind two bricks over the few
  // green pixels they left. A top face whose image is mostly another colour is not seen
  // well enough to be confirmed (it stays a region; from another view it may be).
  // The class's box at the top's level and pose: what step 10h reads and step 10i judges.
  const BoxOnPlane topBox = brickBox(dims, kh);
  const BoxPose topPose{rect.cx, rect.cy, rect.angleRad};
  if (colorFitted) {
    const TopCover cover = SilhouetteFit::topCover(reg_, request.classMap, static_cast<std::uint8_t>(request.classId + 1),
                                                   topBox, topPose);
    if (static_cast<float>(cover.other) > kMaxTopHidden * static_cast<float>(cover.pixels)) {
      stats.add(Counter::RejectedHidden);
      verdict(ClusterVerdict::Hidden);
      return false;
    }
  }
  // The silhouette centre, and the colour fit's, lie at the class's top height (that is
  // where the box was posed; the measured median there is pulled down by the side faces in
  // the cluster).
  const float topH = silhouette || colorFitted ? kh : medianH;
  Detection det =
      makeDetection(request.classId, rect.cx, rect.cy, topH, rect.angleRad, fitCa, fitSa, lengthM, widthM, medianH);
  // Score: 1 for a perfect fit, falling linearly with each relative error.
  const float eL = std::fabs(lengthM - dims.lengthM) / (tolL + inflateL);
  const float eW = std::fabs(widthM - dims.widthM) / (tolW + inflateW);
  const float eH = std::fabs(medianH - kh) / (params_.heightToleranceM + medNoise + params_.planeDistanceM);
  det.score = clamp01(1.0f - (eL + eW + eH) / 3.0f);
  verdict(ClusterVerdict::Accepted);
  *confirmed = true;
  if (!out.push(det)) {
    stats.add(Counter::DroppedDetections);
  } else {
    tops_.push(TopBox{topBox, topPose, colorFitted && level == 1, false, static_cast<std::uint32_t>(out.size() - 1)});
  }
  return true;
}

bool GeometryStage::splitByColour(const RoiRequest& request, const ClassDims& dims, float kh, const float outline[2],
                                  float yawRad, float ca, float sa, float lengthM, float widthM, float medianH,
                                  float sigma, FixedVector<Detection>& out, FrameStats& stats, bool* confirmed) {
  // Step 10c'': a top-height cluster about two bricks wide (side by side, shifted along
  // each other by up to about half a length) or two bricks long (end to end). The class's
  // box is posed on the colour mask twice, from either half of the outline, and the pair
  // stands when each fit holds the class (kMinPairAgreement of its pixels), the two
  // fits stay apart (at least 0.8 of a brick across the cut) and the two silhouettes
  // explain the mask around them: of their bands, at most kMaxPairUnexplained may be the
  // class outside both. A box of another size (a 0.45 x 0.3 m box for two red bricks)
  // leaves its own outline outside them. Both tops are then detections at the level.
  if (request.classMap.empty() || params_.colorFitMaxShiftM <= 0) return false;
  const auto label = static_cast<std::uint8_t>(request.classId + 1);
  const BoxOnPlane box = brickBox(dims, kh);
  for (int sideBySide = 1; sideBySide >= 0; --sideBySide) {
    const float brick = sideBySide ? dims.widthM : dims.lengthM;
    const float otherBrick = sideBySide ? dims.lengthM : dims.widthM;
    const float extent = sideBySide ? widthM : lengthM, other = sideBySide ? lengthM : widthM;
    // Two bricks across the cut (noise widens a far outline by up to a brick's width), one
    // along it (side by side: up to half a length longer where they are shifted).
    if (extent < 1.5f * brick || extent > 2.0f * brick + 2.0f * dims.widthM) continue;
    const float otherMax = (sideBySide ? 1.5f * otherBrick : otherBrick) + 2.0f * dims.widthM;
    if (other < 0.75f * otherBrick || other > otherMax) continue;
    // The cut's direction in the ground basis, and how far along it a half may start off.
    const float ux = sideBySide ? -sa : ca, uy = sideBySide ? ca : sa;
    const float reach = params_.colorFitMaxShiftM + 0.5f * std::max(0.0f, other - otherBrick);
    BoxPose pose[2];
    SilhouetteScore score[2];
    bool fitted = true;
    for (int k = 0; k < 2 && fitted; ++k) {
      const float off = (k == 0 ? -0.25f : 0.25f) * extent;
      pose[k] = BoxPose{outline[0] + off * ux, outline[1] + off * uy, yawRad};
      // Here pixels of another class count against the fit: the pair is a guess that only
      // the mask can back, and a flat plate of another colour next to a smaller box must
      // not stand in for the part of a brick the box lacks.
      fitted = colorFit_.fit(reg_, request.classMap, label, box, reach, &pose[k], &score[k]) &&
               static_cast<float>(score[k].matched) >= kMinPairAgreement * static_cast<float>(score[k].inside);
    }
    const float apart = fitted ? (pose[1].a - pose[0].a) * ux + (pose[1].b - pose[0].b) * uy : 0.0f;
    PairBand bands;
    if (fitted && std::fabs(apart) >= 0.8f * brick) {
      bands = SilhouetteFit::pairBand(reg_, request.classMap, label, box, pose[0], pose[1], 2);
      if (bands.band <= 0 || static_cast<float>(bands.unexplained) > kMaxPairUnexplained * static_cast<float>(bands.band))
        continue;
    } else if (!fitPairAsOne(request, dims, box, outline, yawRad, lengthM, widthM, sideBySide != 0, reach, pose, score,
                             &bands)) {
      continue;
    }
    // Each top's own points, as for a single top (step 10b''): a low box twice a brick wide.
    bool low = false;
    for (int k = 0; k < 2 && !low && sigma > 0; ++k)
      low = lowTopPoints(dims, kh, pose[k].a, pose[k].b, std::cos(pose[k].yawRad), std::sin(pose[k].yawRad), sigma);
    if (low) continue;
    stats.add(Counter::SplitClusters);
    for (int k = 0; k < 2; ++k) {
      const float yaw = wrapAxisAngle(pose[k].yawRad);
      Detection det = makeDetection(request.classId, pose[k].a, pose[k].b, kh, yaw, std::cos(yaw), std::sin(yaw),
                                    dims.lengthM, dims.widthM, medianH);
      // The fit's agreement stands for the size match the depth outline could not give.
      det.score = clamp01(0.5f * (score[k].agreement() + 1.0f - static_cast<float>(bands.unexplained) /
                                                                  static_cast<float>(bands.band)));
      if (!out.push(det)) {
        stats.add(Counter::DroppedDetections);
      } else {
        // A colour pair explains its own band already (kMaxPairUnexplained): not judged again.
        tops_.push(TopBox{box, pose[k], false, false, static_cast<std::uint32_t>(out.size() - 1)});
      }
    }
    *confirmed = true;
    return true;
  }
  return false;
}

bool GeometryStage::fitPairAsOne(const RoiRequest& request, const ClassDims& dims, const BoxOnPlane& box,
                                 const float outline[2], float yawRad, float lengthM, float widthM, bool sideBySide,
                                 float reach, BoxPose pose[2], SilhouetteScore score[2], PairBand* bands) {
  // Step 10c'': where the mask is one colour across the pair, each brick's fit scores alike
  // anywhere on it, and the two fits from either half of the outline failed or met (two red
  // bricks side by side at 5.5 m ended 11 cm apart). The pair's outline is well posed: the
  // box twice a brick across the cut is fitted to the mask, from the outline's axes and its
  // other axis (a red pair side by side, 0.3 x 0.4 m, is longer across the bricks than along
  // them) and, where the outline is nearly square, from its diagonals too (as in step
  // 10c'''), and must hold the class (kMinPairAgreement) with little of it in its band
  // (kMaxDoubleSpill). Its halves are then each refined within a quarter of a brick (they may
  // be shifted along each other) and must stay 0.8 of a brick apart.
  const auto label = static_cast<std::uint8_t>(request.classId + 1);
  const float brick = sideBySide ? dims.widthM : dims.lengthM;
  BoxOnPlane both = box;
  if (sideBySide) {
    both.widthM = 2.0f * dims.widthM;
  } else {
    both.lengthM = 2.0f * dims.lengthM;
  }
  constexpr float kStartYaws[4] = {0.0f, 1.5707963f, 0.78539816f, -0.78539816f};
  const int starts = widthM >= kSquareOutlineRatio * lengthM ? 4 : 2;
  BoxPose fit;
  SilhouetteScore fitScore;
  bool held = false;
  for (int start = 0; start < starts && !held; ++start) {
    fit = BoxPose{outline[0], outline[1], yawRad + kStartYaws[start]};
    held = colorFit_.fit(reg_, request.classMap, label, both, reach, &fit, &fitScore) && fitScore.band > 0 &&
           static_cast<float>(fitScore.matched) >= kMinPairAgreement * static_cast<float>(fitScore.inside) &&
           static_cast<float>(fitScore.bandMatched) <= kMaxDoubleSpill * static_cast<float>(fitScore.band);
  }
  if (!held) return false;
  const float c = std::cos(fit.yawRad), s = std::sin(fit.yawRad);
  const float vx = sideBySide ? -s : c, vy = sideBySide ? c : s;  // across the cut
  for (int k = 0; k < 2; ++k) {
    const float off = (k == 0 ? -0.5f : 0.5f) * brick;
    pose[k] = BoxPose{fit.a + off * vx, fit.b + off * vy, fit.yawRad};
    score[k] = fitScore;
    BoxPose refined = pose[k];
    SilhouetteScore refinedScore;
    if (colorFit_.fit(reg_, request.classMap, label, box, 0.25f * brick, &refined, &refinedScore) &&
        static_cast<float>(refinedScore.matched) >= kMinPairAgreement * static_cast<float>(refinedScore.inside)) {
      pose[k] = refined;
      score[k] = refinedScore;
    }
  }
  const float apart = (pose[1].a - pose[0].a) * vx + (pose[1].b - pose[0].b) * vy;
  if (!(std::fabs(apart) >= 0.8f * brick)) return false;
  // The halves' bands as for any pair: a box of another size (0.45 x 0.3 x 0.12 m for two
  // red bricks) leaves its outline outside them.
  *bands = SilhouetteFit::pairBand(reg_, request.classMap, label, box, pose[0], pose[1], 2);
  return bands->band > 0 &&
         static_cast<float>(bands->unexplained) <= kMaxPairUnexplained * static_cast<float>(bands->band);
}

bool GeometryStage::lowTopPoints(const ClassDims& dims, float kh, float a, float b, float ca, float sa, float sigma) {
  // The inner half of the fitted rectangle (along both axes), every point above the floor.
  const float floorH = kh - 0.75f * dims.heightM;
  const float halfL = 0.25f * dims.lengthM, halfW = 0.25f * dims.widthM;
  scratch_.clear();
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (heights_[i] < floorH) continue;
    const Point3f& p = points_[i];
    const float u = dot3(e1_, p) - a, v = dot3(e2_, p) - b;
    if (std::fabs(u * ca + v * sa) < halfL && std::fabs(-u * sa + v * ca) < halfW) scratch_.push(heights_[i]);
  }
  const std::size_t ni = scratch_.size();
  if (ni < static_cast<std::size_t>(kMinTopPoints)) return false;
  float* const hb = scratch_.data();
  std::nth_element(hb, hb + ni / 2, hb + ni);
  // The median of the top's noise cut below at the floor (see step 10b'), less its noise
  // (as in step 10b) and a centimetre for the fit's placement.
  const float expected = kh + cutMedian((floorH - kh) / sigma) * sigma;
  const float allowed = kLowTopSlackM + params_.noiseSigmas * sigma / std::sqrt(static_cast<float>(ni)) + 0.25f * sigma;
  return hb[ni / 2] < expected - allowed;
}

BoxOnPlane GeometryStage::brickBox(const ClassDims& dims, float topM) const {
  BoxOnPlane box;
  for (int a = 0; a < 3; ++a) {
    box.n[a] = ground_.n[a];
    box.e1[a] = e1_[a];
    box.e2[a] = e2_[a];
  }
  box.d = ground_.d;
  box.bottomM = topM - dims.heightM;
  box.topM = topM;
  box.lengthM = dims.lengthM;
  box.widthM = dims.widthM;
  return box;
}

Detection GeometryStage::makeDetection(int classId, float a, float b, float topH, float yawRad, float ca, float sa,
                                       float lengthM, float widthM, float heightM) const {
  // Step 10e: the detection: the rectangle's centre (not the mean of the points, which
  // drifts towards the densely sampled near side) at the top's height.
  Detection det;
  det.classId = classId;
  const float* nn = ground_.n;
  const float off = topH - ground_.d;  // point = -d n + a e1 + b e2 + h n
  for (int k = 0; k < 3; ++k) det.centerM[k] = a * e1_[k] + b * e2_[k] + off * nn[k];
  float cu = 0, cv = 0;
  reg_.depthPointToColor(Point3f{det.centerM[0], det.centerM[1], det.centerM[2]}, &cu, &cv);
  det.pixel[0] = cu;
  det.pixel[1] = cv;
  det.sizeM[0] = lengthM;
  det.sizeM[1] = widthM;
  det.yawRad = yawRad;
  det.heightM = heightM;
  // The top face's corners in the colour image, for overlays (not part of the output, so
  // libm's last bits here cannot make two platforms disagree).
  for (int k = 0; k < 4; ++k) {
    const float su = (k == 0 || k == 3) ? -0.5f : 0.5f, sv = k < 2 ? -0.5f : 0.5f;
    const float pa = a + su * lengthM * ca - sv * widthM * sa;
    const float pb = b + su * lengthM * sa + sv * widthM * ca;
    Point3f p{pa * e1_[0] + pb * e2_[0] + off * nn[0], pa * e1_[1] + pb * e2_[1] + off * nn[1],
              pa * e1_[2] + pb * e2_[2] + off * nn[2]};
    reg_.depthPointToColor(p, &det.cornersPx[k][0], &det.cornersPx[k][1]);
  }
  return det;
}

template <class Key>
bool GeometryStage::testGroups(const RoiRequest& request, std::size_t begin, std::size_t end, int firstKey, int lastKey,
                               const Key& key, ClusterKind kind, FixedVector<Detection>& out, FrameStats& stats,
                               bool* confirmed) {
  // Group order_[begin, end) key by key (a partition pass per key: at most 8; the unstable
  // std::partition, because the stable one may allocate), then test each group of at least
  // minClusterPoints as a cluster of its own. Points of no key in range are in no group.
  const std::size_t before = out.size();
  const bool wasConfirmed = *confirmed;
  std::uint32_t* first = order_.data() + begin;
  std::uint32_t* const last = order_.data() + end;
  for (int k = firstKey; k <= lastKey; ++k) {
    std::uint32_t* mid = std::partition(first, last, [&](std::uint32_t i) { return key(i) == k; });
    const auto b = static_cast<std::size_t>(first - order_.data()), e = static_cast<std::size_t>(mid - order_.data());
    if (e - b >= static_cast<std::size_t>(params_.minClusterPoints)) testCluster(request, b, e, kind, out, stats, confirmed);
    first = mid;
  }
  if (out.size() > before) return true;
  *confirmed = wasConfirmed;
  return false;
}

const float* GeometryStage::neighbourhoodHeights(std::size_t begin, std::size_t end, int r) {
  // The cluster's points are those of its id (a Whole cluster has one).
  const std::int32_t id = clusterOf_[order_[begin]];
  float* const smooth = levelHeights_.data();
  float window[(2 * kLevelSmoothMaxR + 1) * (2 * kLevelSmoothMaxR + 1)];
  r = std::min(r, kLevelSmoothMaxR);
  for (std::size_t j = begin; j < end; ++j) {
    const std::uint32_t i = order_[j];
    const int cell = static_cast<int>(cellOf_[i]);
    const int gx = cell % gridW_, gy = cell / gridW_;
    std::size_t m = 0;
    for (int y = std::max(0, gy - r); y <= std::min(gridH_ - 1, gy + r); ++y) {
      const std::int32_t* const row = cells_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(gridW_);
      for (int x = std::max(0, gx - r); x <= std::min(gridW_ - 1, gx + r); ++x) {
        const std::int32_t q = row[x];
        if (q >= 0 && clusterOf_[static_cast<std::size_t>(q)] == id) window[m++] = heights_[static_cast<std::size_t>(q)];
      }
    }
    std::nth_element(window, window + m / 2, window + m);  // m >= 1: the point itself
    smooth[i] = window[m / 2];
  }
  return smooth;
}

bool GeometryStage::splitByLevel(const RoiRequest& request, std::size_t begin, std::size_t end, const ClassDims& dims,
                                 float sigma, float zc, FixedVector<Detection>& out, FrameStats& stats, bool* confirmed) {
  // Each point's level is that of the median height of the cluster's points in its grid
  // neighbourhood, (2r + 1)^2 cells with r the largest (up to kLevelSmoothMaxR) whose window
  // spans at most half the brick's width: the median of m points spreads about 1.25 sigma /
  // sqrt(m), so the noise that decides is divided by (2r + 1) / 1.25, and a median keeps the
  // step between two tops where it is (a window across the seam follows its majority). A
  // point's own height decided before, which at 3.7-5 m (noise 0.055-0.1 m a point, a
  // quarter to a half of a brick) split no cluster: a red top on the ground touching one
  // stacked beside it, two red bricks with a third across them. Where no such window fits
  // (a top under six cells wide), the point's own height decides. Either way the split
  // needs that noise well under half a brick (kLevelSplitSigmaFrac).
  const float widthCells = dims.widthM * static_cast<float>(reg_.calibration().depth.fx) / (zc * static_cast<float>(stride_));
  int r = 0;
  while (r < kLevelSmoothMaxR && static_cast<float>(2 * (r + 1) + 1) <= 0.5f * widthCells) ++r;
  const float levelSigma = r > 0 ? 1.25f * sigma / static_cast<float>(2 * r + 1) : sigma;
  if (!(levelSigma < kLevelSplitSigmaFrac * dims.heightM)) return false;
  // Of heights hs (by point), how many of the cluster's lie within `half` of level k, of the
  // level above it and of halfway between.
  struct LevelCounts {
    std::size_t lower = 0, upper = 0, between = 0;
  };
  const auto countsAt = [&](const float* hs, int k, float half) {
    LevelCounts n;
    const float lower = static_cast<float>(k) * dims.heightM, upper = lower + dims.heightM;
    for (std::size_t j = begin; j < end; ++j) {
      const float h = hs[order_[j]];
      n.lower += std::fabs(h - lower) < half ? 1 : 0;
      n.upper += std::fabs(h - upper) < half ? 1 : 0;
      n.between += std::fabs(h - 0.5f * (lower + upper)) < half ? 1 : 0;
    }
    return n;
  };
  const auto minPoints = static_cast<std::size_t>(params_.minClusterPoints);
  // The medians cost a window a point: first the points' own heights must hold
  // minClusterPoints near two neighbouring levels (within the mode window plus a sigma), as
  // two tops' do; one top between the levels (a box of another height) has them in neither.
  if (r > 0) {
    bool nearTwo = false;
    for (int k = 1; k < params_.maxStackLevels && !nearTwo; ++k) {
      const LevelCounts n = countsAt(heights_.data(), k, kLevelModeWindow * dims.heightM + sigma);
      nearTwo = n.lower >= minPoints && n.upper >= minPoints;
    }
    if (!nearTwo) return false;
  }
  const float* const levelH = r > 0 ? neighbourhoodHeights(begin, end, r) : heights_.data();
  auto levelOf = [&](std::uint32_t i) {
    const int k = static_cast<int>(levelH[i] / dims.heightM + 0.5f);
    return std::max(1, std::min(k, params_.maxStackLevels));
  };
  // Two tops make two modes of height: some pair of neighbouring levels must each hold
  // minClusterPoints near the level and, halfway between them, fewer than half as many
  // (windows of the same width). Heights of one top between the levels (a 0.3 m box for
  // 0.2 m bricks), or one level with a tail, stay one cluster. (Two such levels each hold
  // minClusterPoints nearest to them, so each level's cluster below can be tested.)
  // Neighbourhood medians are good to a fraction of the noise, but the windows across the
  // seam between two tops take values between the levels: with them, fewer halfway than
  // near either level suffice (two red tops at 4.8 m, on the ground and stacked: 75 and 64
  // points near the levels, 36 halfway).
  const std::size_t betweenWeight = r > 0 ? 1 : 2;
  bool twoModes = false;
  for (int k = 1; k < params_.maxStackLevels && !twoModes; ++k) {
    const LevelCounts n = countsAt(levelH, k, kLevelModeWindow * dims.heightM);
    twoModes = n.lower >= minPoints && n.upper >= minPoints && betweenWeight * n.between < std::min(n.lower, n.upper);
  }
  if (!twoModes) return false;
  stats.add(Counter::LevelSplitClusters);
  return testGroups(request, begin, end, 1, params_.maxStackLevels, levelOf, ClusterKind::Level, out, stats, confirmed);
}

bool GeometryStage::splitCluster(const RoiRequest& request, std::size_t begin, std::size_t end, float ux, float uy,
                                 float lo, float step, int parts, ClusterKind kind, FixedVector<Detection>& out,
                                 FrameStats& stats, bool* confirmed) {
  if (!(step > 0) || parts < 2) return false;
  stats.add(Counter::SplitClusters);
  // A point's strip: its ground coordinate along (ux, uy), from the outline's lower edge.
  // Points within `seam` of a cut belong to neither strip: where the bricks are shifted
  // against each other, or the cut is a little off, they would be a sliver of the
  // neighbour that lengthens the strip's outline and moves its centre.
  const float seam = std::min(0.02f, 0.15f * step);
  auto strip = [&](std::uint32_t i) {
    const Point3f& p = points_[i];
    const float c = (dot3(e1_, p) * ux + dot3(e2_, p) * uy - lo) / step;
    int s = static_cast<int>(std::floor(c));
    s = s < 0 ? 0 : (s >= parts ? parts - 1 : s);
    const float into = (c - static_cast<float>(s)) * step;  // metres into strip s
    if ((s > 0 && into < seam) || (s + 1 < parts && into > step - seam)) return -1;
    return s;
  };
  // Each strip is a cluster of its own, not split again.
  return testGroups(request, begin, end, 0, parts - 1, strip, kind, out, stats, confirmed);
}

}  // namespace cuboid
