// SPDX-License-Identifier: MIT
// Seeded RANSAC plane fitting with adaptive stop and least-squares refinement (no heap).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/fixed_vector.h"
#include "cuboid/span.h"

namespace cuboid {

/// A 3-D point in metres, depth camera frame (x right, y down, z forward). Plain data so it
/// can live in FixedVector and arenas. Non-finite coordinates mark an unusable point.
struct Point3f {
  float x = 0, y = 0, z = 0;
};

/// The plane n.p + d = 0 with |n| = 1. Fits orient n towards the camera (d >= 0), so
/// signedDistance() is the height above the plane on the camera's side.
struct Plane {
  float n[3] = {0, 0, 1};
  float d = 0;
  float signedDistance(const Point3f& p) const { return n[0] * p.x + n[1] * p.y + n[2] * p.z + d; }
  /// Angle between the two planes' normals, radians in [0, pi/2] (orientation ignored).
  float angleTo(const Plane& other) const;
};

/// Deterministic generator (splitmix64, Steele et al. 2014): only integer arithmetic, so
/// the same seed gives the same sequence on every platform (no std:: distributions).
class SplitMix64 {
public:
  explicit SplitMix64(std::uint64_t seed = 0) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform integer in [0, n), n > 0 (Lemire's multiply-shift, negligible bias).
  std::uint32_t below(std::uint32_t n) {
    return static_cast<std::uint32_t>(((next() >> 32) * static_cast<std::uint64_t>(n)) >> 32);
  }

private:
  std::uint64_t state_;
};

/// Inlier distance at depth z: min(baseM + sigmas * rmsAt1mM * z^2, maxM). Stereo depth
/// noise grows with z^2 (../shared/D435.md sec. 6), so one fixed threshold is either too
/// tight far away or too loose close up.
struct InlierModel {
  float baseM = 0.015f;
  float rmsAt1mM = 0.004f;
  float sigmas = 2.5f;
  float maxM = 0.07f;
  float thresholdAt(float z) const {
    const float t = baseM + sigmas * rmsAt1mM * z * z;
    return t < maxM ? t : maxM;
  }
};

struct RansacParams {
  int maxIterations = 200;     ///< hypotheses at most
  float confidence = 0.999f;   ///< p of the adaptive stop iter >= ln(1-p)/ln(1-w^3)
  int minInliers = 30;         ///< a plane with fewer inliers is NoConsensus
  int maxEvalPoints = 600;     ///< hypotheses are scored on an even subsample of this size
  InlierModel inlier;
};

enum class PlaneFitStatus { Ok, TooFewPoints, Degenerate, NoConsensus };
const char* planeFitStatusName(PlaneFitStatus s);

struct PlaneFit {
  PlaneFitStatus status = PlaneFitStatus::TooFewPoints;
  Plane plane;
  int inliers = 0;     ///< points labelled with the new label (all free points tested)
  int iterations = 0;  ///< hypotheses drawn (including degenerate samples)
  Point3f centroid;    ///< mean of the inliers
};

/// Running sums for a least-squares plane (double, so the result does not depend on the
/// order of summation beyond rounding of the same operations on every platform).
struct ScatterSum {
  double count = 0;
  double s[3] = {0, 0, 0};
  double ss[6] = {0, 0, 0, 0, 0, 0};  // xx xy xz yy yz zz
  void add(const Point3f& p);
  /// Plane through the mean with the normal of least scatter; false when fewer than 3
  /// points or the points are collinear/coincident (two tiny eigenvalues).
  bool solve(Plane* plane, Point3f* centroid) const;
};

/// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations (only + - * /
/// and sqrt, so results are bit-identical across x86-64 and aarch64, unlike the closed form
/// of Eigen's computeDirect, which calls acos/cos/sin from libm). `a` is row-major;
/// eigenvalues ascend in `values`, eigenvector i is column i of row-major `vectors`.
void symmetricEigen3(const double a[9], double values[3], double vectors[9]);

/// Least-squares plane through points (centroid + smallest eigenvector of the scatter
/// matrix). Returns false for fewer than 3 finite points or a degenerate (collinear) set.
bool fitPlaneLeastSquares(Span<const Point3f> points, Plane* plane, Point3f* centroid);

/// RANSAC over the points whose label equals `freeLabel`. The winner is refined by least
/// squares (twice, re-collecting inliers), then its inliers are relabelled `newLabel`.
/// Labels of other points are never touched. Memory: configure() once; fit() is heap-free.
class RansacPlane {
public:
  /// Sizes the work space for up to maxPoints points (set-up only; allocates).
  void configure(std::size_t maxPoints);
  /// Points beyond the configured size are ignored. `rng` advances (seed it per call
  /// site for order-independent results).
  PlaneFit fit(Span<const Point3f> points, Span<std::uint8_t> labels, std::uint8_t freeLabel,
               std::uint8_t newLabel, const RansacParams& params, SplitMix64& rng);

private:
  // The free points and their inlier thresholds, gathered once per fit into plain arrays
  // (k-th free point at k): every pass below reads them in order, without the index
  // indirection and the per-point threshold arithmetic. Sized in configure().
  FixedVector<std::uint32_t> free_;  // indices of the free points
  std::vector<float> fx_, fy_, fz_, ft_;
  std::vector<float> ex_, ey_, ez_, et_;  // the even subsample that scores hypotheses
  std::vector<std::uint8_t> inlier_;      // free point k is a final inlier
};

}  // namespace cuboid
