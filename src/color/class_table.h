// SPDX-License-Identifier: MIT
// ClassTable: one lookup labels a pixel with its brick class (or none) from RGB or YUV.
#pragma once

#include <cstdint>
#include <vector>

#include "color/hsv.h"
#include "cuboid/config.h"
#include "cuboid/image_view.h"
#include "cuboid/status.h"

namespace cuboid {

/// Per-pixel class labelling for every configured class in one pass.
///
/// A pixel's label is 1 + the index of its class in Config::classes, or 0 for none. A pixel
/// belongs to a class if its HSV (rgbToHsv) lies in any of the class's HsvBox'es.
/// Overlap rule: where boxes of several classes contain the pixel, the class listed FIRST in
/// the configuration wins (so a configuration orders classes by priority).
///
/// Speed: a 32 KiB table over RGB quantised to 5 bits a channel (and one over YUV) holds the
/// label of every 8x8x8 cell whose 512 colours all get the same label; cells on a box
/// boundary hold kMixed and fall back to the exact per-pixel test. The result is therefore
/// exactly the per-pixel HSV test, at about one table read a pixel. configure() builds the
/// tables by evaluating all 2^24 colours of each space (tens of milliseconds, set-up only).
class ClassTable {
public:
  static constexpr std::uint8_t kMixed = 0xFF;
  static constexpr int kMaxBoxes = 64;

  /// Builds the tables. Errors: InvalidArgument when there are no classes or more than 254,
  /// OutOfRange when a box is out of range, Unsupported beyond kMaxBoxes boxes in total.
  Status configure(const std::vector<BrickClass>& classes);

  /// Exact label of one HSV value (0 = none).
  std::uint8_t classifyHsv(Hsv8 p) const {
    const std::uint64_t bits = hueBits_[p.h] & satBits_[p.s] & valBits_[p.v];
    return bits == 0 ? std::uint8_t{0} : boxLabel_[__builtin_ctzll(bits)];
  }
  /// Exact label of one RGB colour.
  std::uint8_t classifyRgb(int r, int g, int b) const { return classifyHsv(rgbToHsv(r, g, b)); }
  /// Exact label of one YUV sample (BT.601, yuvToRgb).
  std::uint8_t classifyYuv(int y, int u, int v) const {
    const Rgb8 p = yuvToRgb(y, u, v);
    return classifyRgb(p.r, p.g, p.b);
  }
  /// Fast label of one RGB colour through the cell table; always equals classifyRgb().
  std::uint8_t labelRgb(int r, int g, int b) const {
    const std::uint8_t c = rgbCells_[cellIndex(r, g, b)];
    return c != kMixed ? c : classifyRgb(r, g, b);
  }
  std::uint8_t labelYuv(int y, int u, int v) const {
    const std::uint8_t c = yuvCells_[cellIndex(y, u, v)];
    return c != kMixed ? c : classifyYuv(y, u, v);
  }

  /// Labels a whole image into `labels` (same size; else nothing is written). No heap.
  void labelImage(const ImageView<const Rgb8>& rgb, const ImageView<std::uint8_t>& labels) const;
  /// YUYV input (width in pixels, even). Returns false (nothing written) on a size mismatch
  /// or an odd width.
  bool labelYuyvImage(const ImageView<const std::uint8_t>& yuyv, const ImageView<std::uint8_t>& labels) const;

  int classCount() const { return classCount_; }
  /// Fraction of table cells that need the exact fallback (a measure of boundary density).
  double mixedCellFraction() const;

private:
  static int cellIndex(int a, int b, int c) { return ((a >> 3) << 10) | ((b >> 3) << 5) | (c >> 3); }

  std::uint64_t hueBits_[180] = {};
  std::uint64_t satBits_[256] = {};
  std::uint64_t valBits_[256] = {};
  std::uint8_t boxLabel_[kMaxBoxes] = {};
  std::uint8_t rgbCells_[32768] = {};
  std::uint8_t yuvCells_[32768] = {};
  int classCount_ = 0;
};

}  // namespace cuboid
