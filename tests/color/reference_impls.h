// SPDX-License-Identifier: MIT
// Slow, obviously-correct references for the colour stage's differential tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "cuboid/config.h"

namespace cuboid::test {

/// The textbook RGB -> HSV in double precision, OpenCV 8-bit scale, unrounded:
/// h in [0, 180), s, v in [0, 255].
inline void hsvReference(int r, int g, int b, double& h, double& s, double& v) {
  const double R = r, G = g, B = b;
  const double mx = std::fmax(R, std::fmax(G, B)), mn = std::fmin(R, std::fmin(G, B));
  const double d = mx - mn;
  v = mx;
  s = mx > 0 ? 255.0 * d / mx : 0.0;
  double deg = 0;
  if (d > 0) {
    if (mx == R) deg = 60.0 * (G - B) / d;
    else if (mx == G) deg = 120.0 + 60.0 * (B - R) / d;
    else deg = 240.0 + 60.0 * (R - G) / d;
  }
  if (deg < 0) deg += 360.0;
  h = deg / 2.0;
}

/// BT.601 studio-swing YUV -> RGB in double precision, rounded and clamped.
inline void yuvReference(int y, int u, int v, int& r, int& g, int& b) {
  const double c = 1.164383 * (y - 16), d = u - 128.0, e = v - 128.0;
  auto cl = [](double t) { return static_cast<int>(std::lround(std::fmin(255.0, std::fmax(0.0, t)))); };
  r = cl(c + 1.596027 * e);
  g = cl(c - 0.391762 * d - 0.812968 * e);
  b = cl(c + 2.017232 * d);
}

/// Label of an HSV value by scanning the classes' boxes in configuration order.
inline int classifyReference(const std::vector<BrickClass>& classes, int h, int s, int v) {
  for (std::size_t k = 0; k < classes.size(); ++k) {
    for (const HsvBox& b : classes[k].hsv) {
      bool hueIn;
      if (b.hMin <= b.hMax) hueIn = (h >= b.hMin && h <= b.hMax) || (h == 0 && b.hMax == 180);
      else hueIn = h >= b.hMin || h <= b.hMax;
      if (hueIn && s >= b.sMin && s <= b.sMax && v >= b.vMin && v <= b.vMax) return static_cast<int>(k) + 1;
    }
  }
  return 0;
}

/// 8-connected flood fill labelling of a label grid (0 = background; different labels never
/// join). Ids in raster order of each region's first pixel; -1 for background.
inline std::vector<int> floodFillReference(const std::vector<std::uint8_t>& cls, int w, int h, int& regions) {
  std::vector<int> id(cls.size(), -1);
  std::vector<int> stack;
  regions = 0;
  for (int i = 0; i < w * h; ++i) {
    if (cls[i] == 0 || id[i] >= 0) continue;
    const int label = regions++;
    id[i] = label;
    stack.push_back(i);
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      const int px = p % w, py = p / w;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int qx = px + dx, qy = py + dy;
          if (qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
          const int q = qy * w + qx;
          if (id[q] < 0 && cls[q] == cls[i]) {
            id[q] = label;
            stack.push_back(q);
          }
        }
      }
    }
  }
  return id;
}

}  // namespace cuboid::test
