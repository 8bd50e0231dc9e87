// SPDX-License-Identifier: MIT
// RANSAC plane fitting: seeded sampling, adaptive stop, least-squares refinement.
#include "geometry/ransac_plane.h"

#include <cmath>

namespace cuboid {
namespace {

// Holes and failed deprojections arrive as NaN/inf; they must never enter a sample,
// a score or a least-squares sum.
bool finite(const Point3f& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

// Plane through three points; false when they are (nearly) collinear. The test is relative
// (|a x b| against |a| |b|) so it works at any scale: sin(angle) below 1e-3 is degenerate.
bool planeThrough(const Point3f& p0, const Point3f& p1, const Point3f& p2, Plane* out) {
  const float ax = p1.x - p0.x, ay = p1.y - p0.y, az = p1.z - p0.z;
  const float bx = p2.x - p0.x, by = p2.y - p0.y, bz = p2.z - p0.z;
  const float nx = ay * bz - az * by, ny = az * bx - ax * bz, nz = ax * by - ay * bx;
  const float n2 = nx * nx + ny * ny + nz * nz;
  const float a2 = ax * ax + ay * ay + az * az, b2 = bx * bx + by * by + bz * bz;
  if (!(n2 > 1e-6f * a2 * b2) || !(n2 > 0)) return false;
  const float inv = 1.0f / std::sqrt(n2);
  out->n[0] = nx * inv;
  out->n[1] = ny * inv;
  out->n[2] = nz * inv;
  out->d = -(out->n[0] * p0.x + out->n[1] * p0.y + out->n[2] * p0.z);
  // Orient towards the camera (origin on the positive side).
  if (out->d < 0) {
    for (float& c : out->n) c = -c;
    out->d = -out->d;
  }
  return true;
}

}  // namespace

const char* planeFitStatusName(PlaneFitStatus s) {
  switch (s) {
    case PlaneFitStatus::Ok: return "ok";
    case PlaneFitStatus::TooFewPoints: return "too_few_points";
    case PlaneFitStatus::Degenerate: return "degenerate";
    case PlaneFitStatus::NoConsensus: return "no_consensus";
  }
  return "unknown";
}

float Plane::angleTo(const Plane& o) const {
  float c = std::fabs(n[0] * o.n[0] + n[1] * o.n[1] + n[2] * o.n[2]);
  if (c > 1.0f) c = 1.0f;
  return std::acos(c);
}

// Raw moments in double: metre-scale coordinates with centimetre spreads keep ~10
// significant digits after the mean is subtracted in solve(), far more than needed.
void ScatterSum::add(const Point3f& p) {
  const double x = p.x, y = p.y, z = p.z;
  count += 1;
  s[0] += x;
  s[1] += y;
  s[2] += z;
  ss[0] += x * x;
  ss[1] += x * y;
  ss[2] += x * z;
  ss[3] += y * y;
  ss[4] += y * z;
  ss[5] += z * z;
}

void symmetricEigen3(const double in[9], double values[3], double vectors[9]) {
  double a[3][3], v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a[i][j] = in[i * 3 + j];
  // Cyclic Jacobi (Golub & Van Loan, Matrix Computations, sec. 8.5): each rotation zeroes
  // one off-diagonal entry; 3x3 converges quadratically, 12 sweeps is far beyond needed.
  for (int sweep = 0; sweep < 12; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (off <= 1e-30 * diag || off == 0) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == 0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), sn = t * c;
        for (int k = 0; k < 3; ++k) {  // A <- A J (columns p, q)
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - sn * akq;
          a[k][q] = sn * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {  // A <- J^T A (rows p, q)
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - sn * aqk;
          a[q][k] = sn * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {  // V <- V J
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - sn * vkq;
          v[k][q] = sn * vkp + c * vkq;
        }
      }
    }
  }
  // Sort ascending (a fixed 3-element network keeps it branch-simple and deterministic).
  int order[3] = {0, 1, 2};
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j)
      if (a[order[j]][order[j]] < a[order[i]][order[i]]) {
        const int tmp = order[i];
        order[i] = order[j];
        order[j] = tmp;
      }
  for (int i = 0; i < 3; ++i) {
    values[i] = a[order[i]][order[i]];
    for (int k = 0; k < 3; ++k) vectors[k * 3 + i] = v[k][order[i]];
  }
}

bool ScatterSum::solve(Plane* plane, Point3f* centroid) const {
  if (count < 3) return false;
  // Covariance = E[p p^T] - mean mean^T; its eigenvector of the smallest eigenvalue is
  // the total-least-squares normal (Pearson 1901).
  const double mx = s[0] / count, my = s[1] / count, mz = s[2] / count;
  const double c[9] = {ss[0] / count - mx * mx, ss[1] / count - mx * my, ss[2] / count - mx * mz,
                       ss[1] / count - mx * my, ss[3] / count - my * my, ss[4] / count - my * mz,
                       ss[2] / count - mx * mz, ss[4] / count - my * mz, ss[5] / count - mz * mz};
  double values[3], vectors[9];
  symmetricEigen3(c, values, vectors);
  // Collinear or coincident points: the middle eigenvalue vanishes next to the largest.
  if (!(values[2] > 0) || !(values[1] > 1e-9 * values[2]) || !std::isfinite(values[2])) return false;
  // Normalise again (Jacobi keeps V orthonormal only up to rounding) and orient the
  // normal towards the camera like every other plane in the module.
  double nx = vectors[0], ny = vectors[3], nz = vectors[6];
  const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
  nx /= len;
  ny /= len;
  nz /= len;
  double d = -(nx * mx + ny * my + nz * mz);
  if (d < 0) {
    nx = -nx;
    ny = -ny;
    nz = -nz;
    d = -d;
  }
  plane->n[0] = static_cast<float>(nx);
  plane->n[1] = static_cast<float>(ny);
  plane->n[2] = static_cast<float>(nz);
  plane->d = static_cast<float>(d);
  if (centroid != nullptr) *centroid = Point3f{static_cast<float>(mx), static_cast<float>(my), static_cast<float>(mz)};
  return true;
}

bool fitPlaneLeastSquares(Span<const Point3f> points, Plane* plane, Point3f* centroid) {
  ScatterSum sum;
  for (const Point3f& p : points)
    if (finite(p)) sum.add(p);
  return sum.solve(plane, centroid);
}

void RansacPlane::configure(std::size_t maxPoints) {
  free_.init(maxPoints);
  for (std::vector<float>* v : {&fx_, &fy_, &fz_, &ft_, &ex_, &ey_, &ez_, &et_}) v->assign(maxPoints, 0.0f);
  inlier_.assign(maxPoints, 0);
}

PlaneFit RansacPlane::fit(Span<const Point3f> points, Span<std::uint8_t> labels, std::uint8_t freeLabel,
                          std::uint8_t newLabel, const RansacParams& params, SplitMix64& rng) {
  PlaneFit result;
  // Step 1: the free, finite points (NaN/inf never enter a sample or a sum).
  free_.clear();
  const std::size_t n = points.size() < labels.size() ? points.size() : labels.size();
  float* const fx = fx_.data();
  float* const fy = fy_.data();
  float* const fz = fz_.data();
  float* const ft = ft_.data();
  // Written through raw pointers with the count and the inlier model in locals (the size set
  // once): push() would check the capacity every point, and the float stores would reload
  // the model's parameters.
  const InlierModel inlier = params.inlier;
  std::uint32_t* const freeIdx = free_.data();
  const std::size_t freeCap = free_.capacity();
  std::size_t freeCount = 0;
  // A point is free at most once per index, so while i < freeCap the capacity cannot be
  // reached: only the points past it need the test.
  const std::size_t unchecked = n < freeCap ? n : freeCap;
  const Point3f* const pts = points.data();
  const std::uint8_t* const lab = labels.data();
  const auto take = [&](std::size_t i) {
    freeIdx[freeCount] = static_cast<std::uint32_t>(i);
    const Point3f& p = pts[i];
    fx[freeCount] = p.x;
    fy[freeCount] = p.y;
    fz[freeCount] = p.z;
    ++freeCount;
  };
  for (std::size_t i = 0; i < unchecked; ++i)
    if (lab[i] == freeLabel && finite(pts[i])) take(i);
  for (std::size_t i = unchecked; i < n; ++i) {
    if (lab[i] == freeLabel && finite(pts[i])) {
      if (freeCount == freeCap) break;
      take(i);
    }
  }
  // The thresholds in a loop of their own, which the compiler vectorises (thresholdAt's
  // operations lane by lane).
  for (std::size_t k = 0; k < freeCount; ++k) ft[k] = inlier.thresholdAt(fz[k]);
  free_.resize(freeCount);
  const std::size_t nFree = freeCount;
  const std::size_t minInliers = params.minInliers > 3 ? static_cast<std::size_t>(params.minInliers) : 3;
  if (nFree < 3 || nFree < minInliers) return result;  // TooFewPoints

  // Step 2: an even subsample scores the hypotheses, so the cost per hypothesis is bounded
  // however large the ROI is; the final inlier set is recomputed on all free points.
  const std::size_t evalCap = params.maxEvalPoints > 16 ? static_cast<std::size_t>(params.maxEvalPoints) : 16;
  const std::size_t step = (nFree + evalCap - 1) / evalCap;
  float* const ex = ex_.data();
  float* const ey = ey_.data();
  float* const ez = ez_.data();
  float* const et = et_.data();
  std::size_t nEval = 0;
  for (std::size_t i = 0; i < nFree; i += step, ++nEval) {
    ex[nEval] = fx[i];
    ey[nEval] = fy[i];
    ez[nEval] = fz[i];
    et[nEval] = ft[i];
  }

  // Step 3: hypotheses from 3 distinct random points; keep the one with most inliers.
  // Adaptive stop (Fischler & Bolles 1981; Hartley & Zisserman, sec. 4.7): after the best
  // inlier ratio w is seen, ln(1-p)/ln(1-w^3) iterations find an outlier-free sample with
  // probability p.
  const double logFail = std::log(1.0 - static_cast<double>(params.confidence));
  double needed = static_cast<double>(params.maxIterations);
  std::size_t bestCount = 0;
  Plane best;
  bool haveBest = false;
  int iter = 0;
  int degenerate = 0;
  const auto nFree32 = static_cast<std::uint32_t>(nFree);
  while (iter < params.maxIterations && static_cast<double>(iter) < needed) {
    ++iter;
    // Three distinct indices without rejection loops: draw from shrinking ranges and
    // skip over the ones already taken (a fixed number of draws per hypothesis keeps the
    // random stream, and so the result, identical on every platform).
    const std::uint32_t i0 = rng.below(nFree32);
    std::uint32_t i1 = rng.below(nFree32 - 1);
    if (i1 >= i0) ++i1;
    std::uint32_t i2 = rng.below(nFree32 - 2);
    const std::uint32_t lo = i0 < i1 ? i0 : i1, hi = i0 < i1 ? i1 : i0;
    if (i2 >= lo) ++i2;
    if (i2 >= hi) ++i2;
    Plane h;
    if (!planeThrough(points[free_[i0]], points[free_[i1]], points[free_[i2]], &h)) {
      ++degenerate;
      continue;
    }
    // Scored in blocks; a hypothesis that can no longer beat the best one (the remaining
    // points all inliers would not lift it above bestCount) is dropped early. Only a strictly
    // better count changes anything below, so the outcome is the same as a full count.
    // The distance is signedDistance's expression, term for term.
    const float n0 = h.n[0], n1 = h.n[1], n2 = h.n[2], hd = h.d;
    std::size_t count = 0;
    constexpr std::size_t kBlock = 64;
    for (std::size_t k0 = 0; k0 < nEval; k0 += kBlock) {
      const std::size_t k1 = k0 + kBlock < nEval ? k0 + kBlock : nEval;
      std::size_t blockCount = 0;
      for (std::size_t k = k0; k < k1; ++k)
        blockCount += std::fabs(n0 * ex[k] + n1 * ey[k] + n2 * ez[k] + hd) < et[k] ? 1 : 0;
      count += blockCount;
      if (count + (nEval - k1) <= bestCount) break;
    }
    // Strictly more inliers replaces the best: ties keep the earlier hypothesis.
    if (count > bestCount) {
      bestCount = count;
      best = h;
      haveBest = true;
      const double w = static_cast<double>(count) / static_cast<double>(nEval);
      const double w3 = w * w * w;
      if (w3 >= 1.0) {
        needed = 0;
      } else if (w3 > 0) {
        const double denom = std::log(1.0 - w3);
        if (denom < 0) needed = logFail / denom;
      }
    }
  }
  result.iterations = iter;
  if (!haveBest) {
    result.status = PlaneFitStatus::Degenerate;
    return result;
  }

  // Step 4: least-squares refinement on all free inliers, twice (the refined plane
  // collects a slightly different inlier set; the second round settles it).
  // Each round first marks the inliers (the same test as step 5, in a loop the compiler
  // vectorises: the same float operations lane by lane) and then sums the marked points in
  // order, so the sums are those of one loop that tests and adds point by point.
  std::uint8_t* const in = inlier_.data();
  for (int round = 0; round < 2; ++round) {
    const Plane plane = best;
    for (std::size_t k = 0; k < nFree; ++k)
      in[k] = std::fabs(plane.signedDistance(Point3f{fx[k], fy[k], fz[k]})) < ft[k] ? 1 : 0;
    ScatterSum sum;
    for (std::size_t k = 0; k < nFree; ++k)
      if (in[k] != 0) sum.add(Point3f{fx[k], fy[k], fz[k]});
    Plane refined;
    Point3f centroid;
    if (!sum.solve(&refined, &centroid)) break;
    best = refined;
    result.centroid = centroid;
  }

  // Step 5: final inliers (on every free point) and the consensus check.
  // (The test is evaluated once; the relabelling reuses its verdicts.)
  std::size_t inliers = 0;
  for (std::size_t k = 0; k < nFree; ++k) {
    in[k] = std::fabs(best.signedDistance(Point3f{fx[k], fy[k], fz[k]})) < ft[k] ? 1 : 0;
    inliers += in[k];
  }
  result.plane = best;
  result.inliers = static_cast<int>(inliers);
  if (inliers < minInliers) {
    result.status = PlaneFitStatus::NoConsensus;
    return result;
  }
  for (std::size_t k = 0; k < nFree; ++k) {
    if (in[k] != 0) labels[free_[k]] = newLabel;
  }
  result.status = PlaneFitStatus::Ok;
  return result;
}

}  // namespace cuboid
