// SPDX-License-Identifier: MIT
// Analytic ray casting for synth: a ground plane z = 0 and yaw-oriented boxes (world frame, z up).
#pragma once

#include <Eigen/Core>

namespace cuboid::synth {

/// sin and cos of `angleRad` from a fixed polynomial (Cody-Waite reduction to |r| <= pi/4,
/// Taylor terms to r^16). Uses only + - * and floor, so the result is bit-identical on
/// every IEEE-754 platform built without FMA contraction, unlike libm, whose last bit may
/// depend on the CPU's code path. Error < 2e-16 for |angleRad| < 1e6.
void sinCos(double angleRad, double* sinOut, double* cosOut);

/// A ray origin + t * dir, t > 0. `dir` need not be unit length; t is in units of |dir|.
struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d dir;
};

/// A box standing on its bottom face, rotated about the world z axis by yaw.
/// Local axes: u = (cos, sin, 0) (length), v = (-sin, cos, 0) (width), w = (0, 0, 1).
struct OrientedBox {
  Eigen::Vector3d center{0, 0, 0};  ///< world, metres (the box's centroid)
  double cosYaw = 1, sinYaw = 0;
  Eigen::Vector3d half{0, 0, 0};    ///< half length, half width, half height, metres (> 0)

  /// World point -> box-local coordinates (u, v, w) around the centre.
  Eigen::Vector3d toLocal(const Eigen::Vector3d& p) const;
  /// Box-local (u, v, w) -> world.
  Eigen::Vector3d toWorld(const Eigen::Vector3d& local) const;
};

/// Which face of a box a ray hit: +u -u +v -v +w (top) -w (bottom).
enum class BoxFace : int { PosU = 0, NegU, PosV, NegV, Top, Bottom };

/// A ray's first entry into a box.
struct BoxHit {
  bool hit = false;
  double t = 0;                  ///< ray parameter of the entry point
  BoxFace face = BoxFace::Top;   ///< the face entered
};

/// Slab test in box-local coordinates (Kay & Kajiya). Only entries with t > tMin count; a
/// ray starting inside the box reports no hit (cameras are never inside boxes).
BoxHit intersectBox(const OrientedBox& box, const Ray& ray, double tMin);

/// Ray parameter where the ray meets the plane z = 0, or -1 when it does not (parallel or
/// behind the origin).
double intersectGround(const Ray& ray);

/// World unit normal of a face.
Eigen::Vector3d faceNormal(const OrientedBox& box, BoxFace face);

/// True when the ground footprints of two boxes, each grown by `marginM` a side, overlap
/// (separating-axis test on the two rectangles). A negative margin lets boxes touch.
bool footprintsOverlap(const OrientedBox& a, const OrientedBox& b, double marginM);

}  // namespace cuboid::synth
