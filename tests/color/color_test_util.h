// SPDX-License-Identifier: MIT
// Helpers of the colour tests: painting frames, seeded noise, HSV -> RGB for test colours.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "color/class_table.h"
#include "cuboid/frame.h"
#include "cuboid/image_view.h"

namespace cuboid::test {

/// splitmix64: a tiny deterministic PRNG (same sequence on every platform).
struct SplitMix64 {
  std::uint64_t state;
  explicit SplitMix64(std::uint64_t seed) : state(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform integer in [0, n).
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
};

/// Fills the whole image with one colour.
inline void fill(Image<Rgb8>& img, Rgb8 c) {
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) img.at(x, y) = c;
}

/// Paints the pixels whose centres lie in the rectangle centred (cx, cy), sides len x wid,
/// long side at angle a (radians, image frame).
inline void paintRotatedRect(Image<Rgb8>& img, double cx, double cy, double len, double wid, double a, Rgb8 c) {
  const double ca = std::cos(a), sa = std::sin(a);
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) {
      const double dx = x - cx, dy = y - cy;
      const double u = dx * ca + dy * sa, v = -dx * sa + dy * ca;
      if (std::fabs(u) <= len / 2 && std::fabs(v) <= wid / 2) img.at(x, y) = c;
    }
  }
}

inline Frame rgbFrame(const Image<Rgb8>& img) {
  Frame f;
  f.colorFormat = ColorFormat::Rgb8;
  f.rgb = img.view();
  return f;
}

/// labelImage() gives labelRgb() for every one of the 2^24 RGB colours: one image per red
/// value, g = row, b = column; width 259 leaves a tail after the 16-pixel chunks.
inline ::testing::AssertionResult labelImageMatchesEveryColour(const ClassTable& t) {
  Image<Rgb8> rgb(259, 256);
  Image<std::uint8_t> labels(259, 256);
  for (int r = 0; r < 256; ++r) {
    for (int g = 0; g < 256; ++g)
      for (int x = 0; x < 259; ++x)
        rgb.at(x, g) = Rgb8{static_cast<std::uint8_t>(r), static_cast<std::uint8_t>(g), static_cast<std::uint8_t>(x & 255)};
    t.labelImage(rgb.view().asConst(), labels.view());
    for (int g = 0; g < 256; ++g)
      for (int x = 0; x < 259; ++x)
        if (labels.at(x, g) != t.labelRgb(r, g, x & 255))
          return ::testing::AssertionFailure() << "rgb " << r << "," << g << "," << (x & 255);
  }
  return ::testing::AssertionSuccess();
}

}  // namespace cuboid::test
