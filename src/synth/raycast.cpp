// SPDX-License-Identifier: MIT
// Ray/box and ray/plane intersection and a platform-independent sin/cos for the generator.
#include "synth/raycast.h"

#include <cmath>

namespace cuboid::synth {

void sinCos(double angleRad, double* sinOut, double* cosOut) {
  // Step 1: reduce to r in [-pi/4, pi/4] with k quarter turns. pi/2 is split into a
  // 33-bit head (exact in k * head for |k| < 2^20) and a tail (Cody & Waite 1980).
  constexpr double kHalfPiHi = 1.57079632673412561417;   // pi/2 rounded to 33 bits
  constexpr double kHalfPiLo = 6.07710050650619224932e-11;
  constexpr double kTwoOverPi = 0.63661977236758134308;
  const double k = std::floor(angleRad * kTwoOverPi + 0.5);
  const double r = (angleRad - k * kHalfPiHi) - k * kHalfPiLo;
  // Step 2: Taylor series in Horner form; at |r| <= pi/4 the r^17 / r^18 terms are < 1e-17.
  const double r2 = r * r;
  const double s = r * (1.0 + r2 * (-1.0 / 6 + r2 * (1.0 / 120 + r2 * (-1.0 / 5040 + r2 * (1.0 / 362880 +
                   r2 * (-1.0 / 39916800 + r2 * (1.0 / 6227020800 + r2 * (-1.0 / 1307674368000.0))))))));
  const double c = 1.0 + r2 * (-0.5 + r2 * (1.0 / 24 + r2 * (-1.0 / 720 + r2 * (1.0 / 40320 +
                   r2 * (-1.0 / 3628800 + r2 * (1.0 / 479001600 + r2 * (-1.0 / 87178291200.0 +
                   r2 * (1.0 / 20922789888000.0))))))));
  // Step 3: rotate by the quadrant. fmod on an exact integer-valued double is exact.
  double q = std::fmod(k, 4.0);
  if (q < 0) q += 4.0;
  const int quadrant = static_cast<int>(q);
  switch (quadrant) {
    case 0: *sinOut = s; *cosOut = c; break;
    case 1: *sinOut = c; *cosOut = -s; break;
    case 2: *sinOut = -s; *cosOut = -c; break;
    default: *sinOut = -c; *cosOut = s; break;
  }
}

Eigen::Vector3d OrientedBox::toLocal(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - center;
  return {cosYaw * d.x() + sinYaw * d.y(), -sinYaw * d.x() + cosYaw * d.y(), d.z()};
}

Eigen::Vector3d OrientedBox::toWorld(const Eigen::Vector3d& l) const {
  return {center.x() + cosYaw * l.x() - sinYaw * l.y(), center.y() + sinYaw * l.x() + cosYaw * l.y(),
          center.z() + l.z()};
}

BoxHit intersectBox(const OrientedBox& box, const Ray& ray, double tMin) {
  // Step 1: ray into the box frame (a rotation about z and a shift).
  const Eigen::Vector3d o = box.toLocal(ray.origin);
  const Eigen::Vector3d d{box.cosYaw * ray.dir.x() + box.sinYaw * ray.dir.y(),
                          -box.sinYaw * ray.dir.x() + box.cosYaw * ray.dir.y(), ray.dir.z()};
  // Step 2: intersect the three slabs; the entry is the latest near-plane crossing.
  double tNear = -1e300, tFar = 1e300;
  int nearAxis = -1;
  bool nearPositive = false;
  for (int axis = 0; axis < 3; ++axis) {
    const double h = box.half[axis];
    if (d[axis] == 0.0) {
      if (o[axis] < -h || o[axis] > h) return {};
      continue;
    }
    const double inv = 1.0 / d[axis];
    double t0 = (-h - o[axis]) * inv;
    double t1 = (h - o[axis]) * inv;
    // The ray enters through the -h face when moving in +axis, else through +h.
    bool positiveFace = false;
    if (t0 > t1) {
      const double tmp = t0;
      t0 = t1;
      t1 = tmp;
      positiveFace = true;
    }
    if (t0 > tNear) {
      tNear = t0;
      nearAxis = axis;
      nearPositive = positiveFace;
    }
    if (t1 < tFar) tFar = t1;
    if (tNear > tFar) return {};
  }
  if (nearAxis < 0 || tNear <= tMin) return {};
  BoxHit hit;
  hit.hit = true;
  hit.t = tNear;
  hit.face = static_cast<BoxFace>(nearAxis * 2 + (nearPositive ? 0 : 1));
  return hit;
}

double intersectGround(const Ray& ray) {
  if (ray.dir.z() == 0.0) return -1;
  const double t = -ray.origin.z() / ray.dir.z();
  return t > 0 ? t : -1;
}

Eigen::Vector3d faceNormal(const OrientedBox& box, BoxFace face) {
  const Eigen::Vector3d u{box.cosYaw, box.sinYaw, 0}, v{-box.sinYaw, box.cosYaw, 0}, w{0, 0, 1};
  switch (face) {
    case BoxFace::PosU: return u;
    case BoxFace::NegU: return -u;
    case BoxFace::PosV: return v;
    case BoxFace::NegV: return -v;
    case BoxFace::Top: return w;
    case BoxFace::Bottom: return -w;
  }
  return w;
}

bool footprintsOverlap(const OrientedBox& a, const OrientedBox& b, double marginM) {
  // Separating axes of two rectangles: the two edge directions of each.
  const Eigen::Vector2d axes[4] = {{a.cosYaw, a.sinYaw}, {-a.sinYaw, a.cosYaw}, {b.cosYaw, b.sinYaw}, {-b.sinYaw, b.cosYaw}};
  const Eigen::Vector2d delta{b.center.x() - a.center.x(), b.center.y() - a.center.y()};
  const Eigen::Vector2d au = axes[0] * (a.half.x() + marginM), av = axes[1] * (a.half.y() + marginM);
  const Eigen::Vector2d bu = axes[2] * (b.half.x() + marginM), bv = axes[3] * (b.half.y() + marginM);
  for (const Eigen::Vector2d& axis : axes) {
    const double ra = std::fabs(au.dot(axis)) + std::fabs(av.dot(axis));
    const double rb = std::fabs(bu.dot(axis)) + std::fabs(bv.dot(axis));
    if (std::fabs(delta.dot(axis)) > ra + rb) return false;
  }
  return true;
}

}  // namespace cuboid::synth
