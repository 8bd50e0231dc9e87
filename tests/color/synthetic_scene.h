// SPDX-License-Identifier: MIT
// A seeded 640x360-style test scene for the colour stage: grass, sand, bricks, noise (tests + bench).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "color_test_util.h"
#include "cuboid/image_view.h"

namespace cuboid::test {

/// HSV (h 0..180 OpenCV scale, s, v 0..255, doubles) -> RGB, textbook formula.
inline Rgb8 hsvToRgb(double h, double s, double v) {
  const double hh = std::fmod(h * 2.0 + 360.0, 360.0) / 60.0, ss = s / 255.0, vv = v;
  const int i = static_cast<int>(hh) % 6;
  const double f = hh - std::floor(hh);
  const double p = vv * (1 - ss), q = vv * (1 - ss * f), t = vv * (1 - ss * (1 - f));
  double r = vv, g = t, b = p;
  switch (i) {
    case 0: r = vv; g = t; b = p; break;
    case 1: r = q; g = vv; b = p; break;
    case 2: r = p; g = vv; b = t; break;
    case 3: r = p; g = q; b = vv; break;
    case 4: r = t; g = p; b = vv; break;
    default: r = vv; g = p; b = q; break;
  }
  auto c = [](double x) { return static_cast<std::uint8_t>(std::lround(std::fmin(255.0, std::fmax(0.0, x)))); };
  return Rgb8{c(r), c(g), c(b)};
}

/// One brick in a scene: class index (0 red, 1 green, 2 blue, 3 orange), pixel pose, size.
struct SceneBrick {
  int classId;
  double cx, cy, lengthPx, widthPx, angleRad;
};

/// Paints a scene: grass (yellow-green blades, some pixels inside the green class's box so
/// texture regions appear), a sand/concrete patch, bricks with a lighting gradient and a
/// plate of a slightly different shade at the centre, and per-pixel noise. Deterministic.
inline std::vector<SceneBrick> paintScene(Image<Rgb8>& img, std::uint64_t seed) {
  SplitMix64 rng(seed);
  const int w = img.width(), h = img.height();
  // Ground: grass with vertical blade streaks; a sand patch on the left third.
  std::vector<double> blade(static_cast<std::size_t>(w));
  for (double& b : blade) b = rng.below(1000) / 1000.0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double n = rng.below(1000) / 1000.0;
      const bool sand = x < w / 3 && y > h / 4;
      if (sand) {
        img.at(x, y) = hsvToRgb(14 + 6 * n, 50 + 30 * n, 150 + 40 * n);
      } else {
        const double b = blade[static_cast<std::size_t>((x + y / 7) % w)];
        img.at(x, y) = hsvToRgb(30 + 22 * b, 70 + 100 * n, 50 + 110 * b * n + 20);
      }
    }
  }
  // Bricks at about 3 m (fx ~454: 0.2 m ~ 30 px), sizes per ../shared/BRICKS.md.
  const double px = 30.0 / 0.20;
  std::vector<SceneBrick> bricks = {
      {0, 120, 90, 0.30 * px, 0.20 * px, 0.4},  {1, 300, 80, 0.60 * px, 0.20 * px, -0.2},
      {2, 420, 220, 1.20 * px, 0.20 * px, 0.1}, {3, 330, 300, 1.80 * px, 0.20 * px, -0.05},
      {0, 560, 110, 0.30 * px, 0.20 * px, 1.2},
  };
  const double hue[4] = {2, 66, 108, 15}, sat[4] = {210, 190, 200, 220};
  for (const SceneBrick& b : bricks) {
    const double ca = std::cos(b.angleRad), sa = std::sin(b.angleRad);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const double dx = x - b.cx, dy = y - b.cy;
        const double u = dx * ca + dy * sa, v = -dx * sa + dy * ca;
        if (std::fabs(u) > b.lengthPx / 2 || std::fabs(v) > b.widthPx / 2) continue;
        const bool plate = std::fabs(u) < 0.075 * px && std::fabs(v) < 0.1 * px;
        const double light = 170 + 50 * (u / b.lengthPx) + rng.below(20);
        const double hh = hue[b.classId] + (plate ? 3 : 0) + (rng.below(5) - 2);
        img.at(x, y) = hsvToRgb(hh < 0 ? hh + 180 : hh, sat[b.classId] - (plate ? 30 : 0) + rng.below(20) - 10, light);
      }
    }
  }
  // Sensor noise on everything.
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      Rgb8& p = img.at(x, y);
      auto jitter = [&](std::uint8_t c) {
        const int t = c + rng.below(13) - 6;
        return static_cast<std::uint8_t>(t < 0 ? 0 : (t > 255 ? 255 : t));
      };
      p = Rgb8{jitter(p.r), jitter(p.g), jitter(p.b)};
    }
  }
  return bricks;
}

/// RGB -> YUYV (BT.601 studio swing, chroma of each pixel pair averaged): the camera's format.
inline std::vector<std::uint8_t> toYuyv(const Image<Rgb8>& img) {
  const int w = img.width(), h = img.height();
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w * 2 * h));
  auto clamp8 = [](double t) { return static_cast<std::uint8_t>(std::lround(std::fmin(255.0, std::fmax(0.0, t)))); };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x + 1 < w; x += 2) {
      const Rgb8 a = img.at(x, y), b = img.at(x + 1, y);
      auto luma = [](Rgb8 p) { return 16 + 0.256788 * p.r + 0.504129 * p.g + 0.097906 * p.b; };
      const double r = (a.r + b.r) / 2.0, g = (a.g + b.g) / 2.0, bl = (a.b + b.b) / 2.0;
      std::uint8_t* q = &out[static_cast<std::size_t>(y * w * 2 + x * 2)];
      q[0] = clamp8(luma(a));
      q[1] = clamp8(128 - 0.148223 * r - 0.290993 * g + 0.439216 * bl);
      q[2] = clamp8(luma(b));
      q[3] = clamp8(128 + 0.439216 * r - 0.367788 * g - 0.071427 * bl);
    }
  }
  return out;
}

}  // namespace cuboid::test
