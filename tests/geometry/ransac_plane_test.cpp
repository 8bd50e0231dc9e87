// SPDX-License-Identifier: MIT
// RANSAC plane fitting: accuracy with outliers, determinism, degenerate input, eigen solver.
#include "geometry/ransac_plane.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

namespace cuboid {
namespace {

constexpr float kPi = 3.14159265f;

float uniform(SplitMix64& g) { return static_cast<float>(g.next() >> 40) / 16777216.0f; }

// Points on the plane n.p + d = 0 (noise sigma along n) plus a share of uniform outliers
// in a 4 m box in front of the camera.
std::vector<Point3f> planeCloud(const Plane& plane, int count, float outlierFrac, float sigma, std::uint64_t seed) {
  SplitMix64 g(seed);
  // Two in-plane directions.
  const float* n = plane.n;
  float a[3] = {1, 0, 0};
  if (std::fabs(n[0]) > 0.9f) a[0] = 0, a[1] = 1;
  float u[3] = {n[1] * a[2] - n[2] * a[1], n[2] * a[0] - n[0] * a[2], n[0] * a[1] - n[1] * a[0]};
  const float ul = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  for (float& c : u) c /= ul;
  const float v[3] = {n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]};
  std::vector<Point3f> pts;
  for (int i = 0; i < count; ++i) {
    if (uniform(g) < outlierFrac) {
      pts.push_back(Point3f{4 * uniform(g) - 2, 4 * uniform(g) - 2, 0.5f + 4 * uniform(g)});
      continue;
    }
    const float s = 3 * uniform(g) - 1.5f, t = 3 * uniform(g) - 1.5f;
    float gauss = -6;
    for (int k = 0; k < 12; ++k) gauss += uniform(g);
    const float off = sigma * gauss;
    Point3f p;
    p.x = -plane.d * n[0] + s * u[0] + t * v[0] + off * n[0];
    p.y = -plane.d * n[1] + s * u[1] + t * v[1] + off * n[1];
    p.z = -plane.d * n[2] + s * u[2] + t * v[2] + off * n[2];
    pts.push_back(p);
  }
  return pts;
}

Plane makePlane(float nx, float ny, float nz, float d) {
  const float l = std::sqrt(nx * nx + ny * ny + nz * nz);
  Plane p;
  p.n[0] = nx / l;
  p.n[1] = ny / l;
  p.n[2] = nz / l;
  p.d = d;
  return p;
}

RansacParams tightParams() {
  RansacParams p;
  p.inlier.baseM = 0.01f;
  p.inlier.rmsAt1mM = 0;
  p.minInliers = 30;
  return p;
}

TEST(RansacPlane, FindsPlaneWithin1DegAnd5mmAt30PercentOutliers) {
  const Plane truths[] = {makePlane(0, -0.6f, -0.8f, 1.5f), makePlane(0.2f, -1, -0.3f, 2.0f),
                          makePlane(0.1f, 0.05f, -1, 3.0f), makePlane(-0.5f, -0.5f, -0.7f, 0.8f)};
  RansacPlane ransac;
  ransac.configure(5000);
  int trial = 0;
  for (const Plane& truth : truths) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed, ++trial) {
      const std::vector<Point3f> pts = planeCloud(truth, 3000, 0.30f, 0.003f, seed * 977);
      std::vector<std::uint8_t> labels(pts.size(), 0xFF);
      SplitMix64 rng(seed);
      const PlaneFit fit = ransac.fit(Span<const Point3f>(pts.data(), pts.size()),
                                      Span<std::uint8_t>(labels.data(), labels.size()), 0xFF, 0, tightParams(), rng);
      ASSERT_EQ(fit.status, PlaneFitStatus::Ok) << planeFitStatusName(fit.status);
      const float angle = fit.plane.angleTo(truth);
      EXPECT_LT(angle, 1.0f * kPi / 180) << "trial " << trial;
      EXPECT_NEAR(fit.plane.d, truth.d, 0.005f) << "trial " << trial;
      // Same orientation convention (towards the camera): normals agree in sign.
      EXPECT_GT(fit.plane.n[0] * truth.n[0] + fit.plane.n[1] * truth.n[1] + fit.plane.n[2] * truth.n[2], 0.99f);
      EXPECT_GT(fit.inliers, 1900);
      EXPECT_LT(fit.iterations, 200) << "the adaptive stop should end early at w ~ 0.7";
      int labelled = 0;
      for (std::uint8_t l : labels) labelled += l == 0;
      EXPECT_EQ(labelled, fit.inliers);
    }
  }
}

TEST(RansacPlane, SameSeedSameResultDifferentSeedSamePlane) {
  const Plane truth = makePlane(0, -0.7f, -0.7f, 1.2f);
  const std::vector<Point3f> pts = planeCloud(truth, 2000, 0.4f, 0.004f, 42);
  RansacPlane ransac;
  ransac.configure(pts.size());
  auto run = [&](std::uint64_t seed) {
    std::vector<std::uint8_t> labels(pts.size(), 0xFF);
    SplitMix64 rng(seed);
    return ransac.fit(Span<const Point3f>(pts.data(), pts.size()), Span<std::uint8_t>(labels.data(), labels.size()),
                      0xFF, 0, tightParams(), rng);
  };
  const PlaneFit a = run(5), b = run(5), c = run(6);
  EXPECT_EQ(std::memcmp(&a.plane, &b.plane, sizeof(Plane)), 0);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_LT(c.plane.angleTo(a.plane), 0.5f * kPi / 180);
}

TEST(RansacPlane, RepeatedExtractionLargestFirst) {
  // Two planes: 2000 ground points, 800 top-face points 0.2 m above.
  const Plane ground = makePlane(0, -0.8f, -0.6f, 1.5f);
  Plane top = ground;
  top.d = 1.3f;
  std::vector<Point3f> pts = planeCloud(ground, 2000, 0.0f, 0.003f, 1);
  const std::vector<Point3f> more = planeCloud(top, 800, 0.0f, 0.003f, 2);
  pts.insert(pts.end(), more.begin(), more.end());
  std::vector<std::uint8_t> labels(pts.size(), 0xFF);
  RansacPlane ransac;
  ransac.configure(pts.size());
  SplitMix64 rng(3);
  const Span<const Point3f> sp(pts.data(), pts.size());
  const Span<std::uint8_t> sl(labels.data(), labels.size());
  const PlaneFit first = ransac.fit(sp, sl, 0xFF, 0, tightParams(), rng);
  const PlaneFit second = ransac.fit(sp, sl, 0xFF, 1, tightParams(), rng);
  ASSERT_EQ(first.status, PlaneFitStatus::Ok);
  ASSERT_EQ(second.status, PlaneFitStatus::Ok);
  EXPECT_NEAR(first.plane.d, 1.5f, 0.005f);
  EXPECT_NEAR(second.plane.d, 1.3f, 0.005f);
  EXPECT_GT(first.inliers, second.inliers);
  const PlaneFit third = ransac.fit(sp, sl, 0xFF, 2, tightParams(), rng);
  EXPECT_NE(third.status, PlaneFitStatus::Ok);
}

TEST(RansacPlane, DegenerateInputReportsStatus) {
  RansacPlane ransac;
  ransac.configure(100);
  SplitMix64 rng(1);
  std::vector<std::uint8_t> labels(100, 0xFF);
  const Span<std::uint8_t> sl(labels.data(), labels.size());
  // Empty and fewer than 3 points.
  EXPECT_EQ(ransac.fit(Span<const Point3f>(), sl, 0xFF, 0, tightParams(), rng).status, PlaneFitStatus::TooFewPoints);
  const Point3f two[2] = {{0, 0, 1}, {1, 0, 1}};
  RansacParams small = tightParams();
  small.minInliers = 3;
  EXPECT_EQ(ransac.fit(Span<const Point3f>(two, 2), sl, 0xFF, 0, small, rng).status, PlaneFitStatus::TooFewPoints);
  // Collinear points: every sample is degenerate.
  std::vector<Point3f> line;
  for (int i = 0; i < 60; ++i) line.push_back(Point3f{0.01f * static_cast<float>(i), 0.02f * static_cast<float>(i), 2});
  const PlaneFit lf = ransac.fit(Span<const Point3f>(line.data(), line.size()), sl, 0xFF, 0, tightParams(), rng);
  EXPECT_EQ(lf.status, PlaneFitStatus::Degenerate);
  for (std::uint8_t l : labels) EXPECT_EQ(l, 0xFF);
  // All NaN: nothing usable.
  std::vector<Point3f> nan(60, Point3f{std::nanf(""), 0, 1});
  EXPECT_EQ(ransac.fit(Span<const Point3f>(nan.data(), nan.size()), sl, 0xFF, 0, tightParams(), rng).status,
            PlaneFitStatus::TooFewPoints);
  // Scattered points with no plane of 30: NoConsensus.
  SplitMix64 g(9);
  std::vector<Point3f> cloud;
  for (int i = 0; i < 60; ++i) cloud.push_back(Point3f{uniform(g) * 4, uniform(g) * 4, 1 + uniform(g) * 4});
  EXPECT_EQ(ransac.fit(Span<const Point3f>(cloud.data(), cloud.size()), sl, 0xFF, 0, tightParams(), rng).status,
            PlaneFitStatus::NoConsensus);
}

TEST(RansacPlane, NanPointsAreIgnored) {
  const Plane truth = makePlane(0, -1, -1, 1.0f);
  std::vector<Point3f> pts = planeCloud(truth, 500, 0.1f, 0.002f, 5);
  for (std::size_t i = 0; i < pts.size(); i += 7) pts[i].y = std::nanf("");
  std::vector<std::uint8_t> labels(pts.size(), 0xFF);
  RansacPlane ransac;
  ransac.configure(pts.size());
  SplitMix64 rng(2);
  const PlaneFit fit = ransac.fit(Span<const Point3f>(pts.data(), pts.size()),
                                  Span<std::uint8_t>(labels.data(), labels.size()), 0xFF, 0, tightParams(), rng);
  ASSERT_EQ(fit.status, PlaneFitStatus::Ok);
  EXPECT_TRUE(std::isfinite(fit.plane.d));
  EXPECT_LT(fit.plane.angleTo(truth), 1.0f * kPi / 180);
  for (std::size_t i = 0; i < pts.size(); i += 7) EXPECT_EQ(labels[i], 0xFF);
}

TEST(SymmetricEigen3, MatchesKnownDecomposition) {
  // A = Q diag(1, 4, 9) Q^T for a rotation Q.
  const double c = std::cos(0.3), s = std::sin(0.3);
  const double q[9] = {c, -s, 0, s * 0.8, c * 0.8, -0.6, s * 0.6, c * 0.6, 0.8};
  const double lambda[3] = {1, 4, 9};
  double a[9] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) a[i * 3 + j] += q[i * 3 + k] * lambda[k] * q[j * 3 + k];
  double values[3], vectors[9];
  symmetricEigen3(a, values, vectors);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(values[i], lambda[i], 1e-12);
  for (int col = 0; col < 3; ++col) {
    double dotq = 0;
    for (int k = 0; k < 3; ++k) dotq += vectors[k * 3 + col] * q[k * 3 + col];
    EXPECT_NEAR(std::fabs(dotq), 1.0, 1e-12);
  }
}

TEST(FitPlaneLeastSquares, RejectsCollinearAndAcceptsPlane) {
  const Point3f line[4] = {{0, 0, 1}, {1, 1, 1}, {2, 2, 1}, {3, 3, 1}};
  Plane p;
  EXPECT_FALSE(fitPlaneLeastSquares(Span<const Point3f>(line, 4), &p, nullptr));
  const Point3f square[4] = {{0, 0, 2}, {1, 0, 2}, {0, 1, 2}, {1, 1, 2}};
  ASSERT_TRUE(fitPlaneLeastSquares(Span<const Point3f>(square, 4), &p, nullptr));
  EXPECT_NEAR(p.n[2], -1.0f, 1e-6f);
  EXPECT_NEAR(p.d, 2.0f, 1e-6f);
}

}  // namespace
}  // namespace cuboid
