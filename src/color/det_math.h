// SPDX-License-Identifier: MIT
// Deterministic atan2 from +, *, /, sqrt only, so angles are bit-identical on x86-64 and aarch64.
#pragma once

#include <cmath>

namespace cuboid::detail {

/// atan2(y, x) in (-pi, pi], absolute error below 1e-12. Built only from IEEE operations that
/// are correctly rounded everywhere (+ - * / sqrt); libm's atan2 is not guaranteed to give
/// the same last bit on every platform. The colour sources are compiled with
/// -ffp-contract=off (src/color/CMakeLists.txt) so no fused multiply-add changes a result.
inline double atan2Det(double y, double x) {
  constexpr double kPi = 3.14159265358979323846;
  if (x == 0.0 && y == 0.0) return 0.0;
  const double ax = std::fabs(x), ay = std::fabs(y);
  // Step 1: t = min/max in [0, 1], so atan(t) is in [0, pi/4].
  const bool swapped = ay > ax;
  double t = swapped ? ax / ay : ay / ax;
  // Step 2: two half-angle reductions atan(t) = 2 atan(t / (1 + sqrt(1 + t^2))) bring t
  // below tan(pi/16) ~ 0.199, where the odd Taylor series to t^23 is exact to < 1e-17.
  t = t / (1.0 + std::sqrt(1.0 + t * t));
  t = t / (1.0 + std::sqrt(1.0 + t * t));
  const double t2 = t * t;
  double sum = 0.0;
  for (int k = 23; k >= 1; k -= 2) sum = sum * t2 + ((k / 2) % 2 == 0 ? 1.0 : -1.0) / k;
  double a = 4.0 * t * sum;
  // Step 3: undo the octant folding.
  if (swapped) a = kPi / 2 - a;
  if (x < 0) a = kPi - a;
  return y < 0 ? -a : a;
}

}  // namespace cuboid::detail
