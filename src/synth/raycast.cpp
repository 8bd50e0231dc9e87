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

Vec3 OrientedBox::toLocal(const Vec3& p) const {
  const Vec3 d = p - center;
  return {cosYaw * d.x() + sinYaw * d.y(), -sinYaw * d.x() + cosYaw * d.y(), d.z()};
}

Vec3 OrientedBox::toWorld(const Vec3& l) const {
  return {center.x() + cosYaw * l.x() - sinYaw * l.y(), center.y() + sinYaw * l.x() + cosYaw * l.y(),
          center.z() + l.z()};
}

// The slab method: a box is the intersection of three pairs of parallel planes, so a ray
// is inside it for the overlap of its three [enter, leave] intervals. Working in the box's
// own frame keeps the planes axis-aligned, which makes each interval two divisions.
BoxHit intersectBox(const OrientedBox& box, const Ray& ray, double tMin) {
  // Step 1: ray into the box frame (a rotation about z and a shift).
  const Vec3 o = box.toLocal(ray.origin);
  const Vec3 d{box.cosYaw * ray.dir.x() + box.sinYaw * ray.dir.y(),
                          -box.sinYaw * ray.dir.x() + box.cosYaw * ray.dir.y(), ray.dir.z()};
  // Step 2: intersect the three slabs; the entry is the latest near-plane crossing.
  double tNear = -1e300, tFar = 1e300;
  int nearAxis = -1;
  bool nearPositive = false;
  for (int axis = 0; axis < 3; ++axis) {
    const double h = box.half[axis];
    // Parallel to this slab: inside it for all t, or never.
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
  // No near plane at all (cannot happen for a finite box) or the entry lies behind the
  // origin: a camera inside a box, or a shadow ray leaving its own surface.
  if (nearAxis < 0 || tNear <= tMin) return {};
  BoxHit hit;
  hit.hit = true;
  hit.t = tNear;
  hit.face = static_cast<BoxFace>(nearAxis * 2 + (nearPositive ? 0 : 1));
  return hit;
}

// The ground is the world plane z = 0; a ray parallel to it never meets it.
double intersectGround(const Ray& ray) {
  if (ray.dir.z() == 0.0) return -1;
  const double t = -ray.origin.z() / ray.dir.z();
  return t > 0 ? t : -1;
}

Vec3 faceNormal(const OrientedBox& box, BoxFace face) {
  const Vec3 u{box.cosYaw, box.sinYaw, 0}, v{-box.sinYaw, box.cosYaw, 0}, w{0, 0, 1};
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

// Two convex polygons are disjoint iff some edge normal separates their projections
// (separating axis theorem); rectangles have only two edge directions each.
bool footprintsOverlap(const OrientedBox& a, const OrientedBox& b, double marginM) {
  // Separating axes of two rectangles: the two edge directions of each.
  const double axes[4][2] = {{a.cosYaw, a.sinYaw}, {-a.sinYaw, a.cosYaw}, {b.cosYaw, b.sinYaw}, {-b.sinYaw, b.cosYaw}};
  const double dx = b.center.x() - a.center.x(), dy = b.center.y() - a.center.y();
  const double ha[2] = {a.half.x() + marginM, a.half.y() + marginM}, hb[2] = {b.half.x() + marginM, b.half.y() + marginM};
  for (const auto& axis : axes) {
    const double ra = std::fabs(ha[0] * (axes[0][0] * axis[0] + axes[0][1] * axis[1])) +
                      std::fabs(ha[1] * (axes[1][0] * axis[0] + axes[1][1] * axis[1]));
    const double rb = std::fabs(hb[0] * (axes[2][0] * axis[0] + axes[2][1] * axis[1])) +
                      std::fabs(hb[1] * (axes[3][0] * axis[0] + axes[3][1] * axis[1]));
    if (std::fabs(dx * axis[0] + dy * axis[1]) > ra + rb) return false;
  }
  return true;
}

}  // namespace cuboid::synth
