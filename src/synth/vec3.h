// SPDX-License-Identifier: MIT
// Vec3/Mat3: plain scalar double vector maths for synth, with a fixed order of operations.
#pragma once

#include <cmath>

namespace cuboid::synth {

// Why not Eigen here: Eigen's NEON path fuses multiply-adds (vfmaq_f64) on aarch64 while
// SSE2 rounds each step, so the same expression gives different last bits on the two
// machines, and the generator's output must be byte-identical on both. Every operation
// below is one IEEE-rounded + - * / or sqrt, in the order written (built with
// -ffp-contract=off, see CMakeLists.txt).

/// A 3-vector of doubles (Eigen-like accessors so the code reads the same).
struct Vec3 {
  double v[3] = {0, 0, 0};

  Vec3() = default;
  Vec3(double x, double y, double z) : v{x, y, z} {}
  static Vec3 Zero() { return {0, 0, 0}; }
  static Vec3 UnitX() { return {1, 0, 0}; }
  static Vec3 UnitZ() { return {0, 0, 1}; }

  double x() const { return v[0]; }
  double y() const { return v[1]; }
  double z() const { return v[2]; }
  double operator[](int i) const { return v[i]; }
  double& operator[](int i) { return v[i]; }

  double dot(const Vec3& o) const { return v[0] * o.v[0] + v[1] * o.v[1] + v[2] * o.v[2]; }
  Vec3 cross(const Vec3& o) const {
    return {v[1] * o.v[2] - v[2] * o.v[1], v[2] * o.v[0] - v[0] * o.v[2], v[0] * o.v[1] - v[1] * o.v[0]};
  }
  double squaredNorm() const { return dot(*this); }
  double norm() const { return std::sqrt(squaredNorm()); }
  Vec3 normalized() const {
    const double n = norm();
    return {v[0] / n, v[1] / n, v[2] / n};
  }
  Vec3& operator+=(const Vec3& o) {
    v[0] += o.v[0], v[1] += o.v[1], v[2] += o.v[2];
    return *this;
  }
  Vec3& operator*=(double s) {
    v[0] *= s, v[1] *= s, v[2] *= s;
    return *this;
  }
};

inline Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.v[0] + b.v[0], a.v[1] + b.v[1], a.v[2] + b.v[2]}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.v[0] - b.v[0], a.v[1] - b.v[1], a.v[2] - b.v[2]}; }
inline Vec3 operator-(const Vec3& a) { return {-a.v[0], -a.v[1], -a.v[2]}; }
inline Vec3 operator*(const Vec3& a, double s) { return {a.v[0] * s, a.v[1] * s, a.v[2] * s}; }
inline Vec3 operator*(double s, const Vec3& a) { return {s * a.v[0], s * a.v[1], s * a.v[2]}; }

/// A 3x3 matrix of doubles, row-major m[row][col].
struct Mat3 {
  double m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

  Mat3() = default;
  Mat3(double a, double b, double c, double d, double e, double f, double g, double h, double i)
      : m{{a, b, c}, {d, e, f}, {g, h, i}} {}
  static Mat3 Identity() { return {}; }
  /// From a row-major array of 9 (camera.json's rotation layout).
  static Mat3 fromRowMajor(const double* r) { return {r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8]}; }

  Mat3 transpose() const {
    return {m[0][0], m[1][0], m[2][0], m[0][1], m[1][1], m[2][1], m[0][2], m[1][2], m[2][2]};
  }
  Vec3 operator*(const Vec3& p) const {
    return {m[0][0] * p.v[0] + m[0][1] * p.v[1] + m[0][2] * p.v[2], m[1][0] * p.v[0] + m[1][1] * p.v[1] + m[1][2] * p.v[2],
            m[2][0] * p.v[0] + m[2][1] * p.v[1] + m[2][2] * p.v[2]};
  }
  Mat3 operator*(const Mat3& o) const {
    Mat3 r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r.m[i][j] = m[i][0] * o.m[0][j] + m[i][1] * o.m[1][j] + m[i][2] * o.m[2][j];
    return r;
  }
  Mat3 operator+(const Mat3& o) const {
    Mat3 r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r.m[i][j] = m[i][j] + o.m[i][j];
    return r;
  }
  Mat3 operator*(double s) const {
    Mat3 r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r.m[i][j] = m[i][j] * s;
    return r;
  }
};

inline Mat3 operator*(double s, const Mat3& a) { return a * s; }

}  // namespace cuboid::synth
