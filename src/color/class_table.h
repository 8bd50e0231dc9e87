// SPDX-License-Identifier: MIT
// ClassTable: one lookup labels a pixel with its brick class (or none) from RGB or YUV.
#pragma once

#include <cstdint>
#include <vector>

#include "color/hsv.h"
#include "color/row_span.h"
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
/// Speed: a two-level table over RGB. The top 5 bits of each channel pick one of 32768 cells
/// of 8x8x8 colours; each cell holds the offset of a 512-byte block with the label of every
/// colour in it. Cells whose colours all share one label point to a shared constant block, so
/// only cells on a box boundary own a block (about 13 % with the defaults, ~2 MiB). The label
/// is then two dependent loads and no branch, and it is exactly the per-pixel HSV test.
/// labelImage() forms the two indices of 16 pixels at a time with SIMD (SSE2 on x86-64, NEON
/// on ARM, a scalar twin elsewhere), so a pixel costs its two table reads, one add and a store.
/// Before that, a conservative pre-test (PreTest: a value/saturation cone and two limits by
/// hue, fitted to the labelled colours at configure and checked there on every one of them)
/// writes 0 for chunks in which no pixel can be labelled (grey, dark or pale ground, grass,
/// sand), without any table read. On x86-64 CPUs with AVX2 (found at run time, wideSimd())
/// the pre-test runs on 32 pixels a step and on every step; the halves it passes are looked
/// up as above. The labels are the same on either path.
/// labelYuyvImage() does the same over a second two-level table indexed by (Y, U, V), whose
/// every entry is labelYuv() of its triple (BT.601 yuvToRgb, then the RGB table), so a YUYV
/// pixel costs about what an RGB one does (no pre-test there; the table adds ~2 MiB). Tests
/// check both against labelRgb()/labelYuv() on every input. configure() builds the tables by
/// evaluating all 2^24 colours and all 2^24 YUV triples (set-up only, ~0.2 s).
class ClassTable {
public:
  static constexpr int kMaxBoxes = 64;

  /// Builds the tables. Errors: InvalidArgument when there are no classes or more than 254,
  /// OutOfRange when a box is out of range, Unsupported beyond kMaxBoxes boxes in total.
  Status configure(const std::vector<BrickClass>& classes);

  /// Exact label of one HSV value (0 = none).
  std::uint8_t classifyHsv(Hsv8 p) const {
    const std::uint64_t bits = hueBits_[p.h] & satBits_[p.s] & valBits_[p.v];
    return bits == 0 ? std::uint8_t{0} : boxLabel_[__builtin_ctzll(bits)];
  }
  /// Exact label of one RGB colour, computed (no table).
  std::uint8_t classifyRgb(int r, int g, int b) const { return classifyHsv(rgbToHsv(r, g, b)); }
  /// Label of one RGB colour through the table; always equals classifyRgb() once configured.
  std::uint8_t labelRgb(int r, int g, int b) const {
    const std::size_t cell = static_cast<std::size_t>(((r >> 3) << 10) | ((g >> 3) << 5) | (b >> 3));
    const std::size_t fine = static_cast<std::size_t>(((r & 7) << 6) | ((g & 7) << 3) | (b & 7));
    return blocks_[cellBase_[cell] + fine];
  }
  /// Label of one YUV sample (BT.601 studio swing, yuvToRgb).
  std::uint8_t labelYuv(int y, int u, int v) const {
    const Rgb8 p = yuvToRgb(y, u, v);
    return labelRgb(p.r, p.g, p.b);
  }

  /// Labels a whole image into `labels` (same size; else nothing is written). No heap.
  /// With `spans` (height entries), spans[y] receives the columns of row y that were looked
  /// up (from the first to the last chunk not rejected by the pre-test, and the tail's
  /// non-zero labels): all labels of the row outside it are 0.
  void labelImage(const ImageView<const Rgb8>& rgb, const ImageView<std::uint8_t>& labels,
                  RowSpan* spans = nullptr) const;
  /// YUYV input (width in pixels, even). Returns false (nothing written) on a size mismatch
  /// or an odd width.
  bool labelYuyvImage(const ImageView<const std::uint8_t>& yuyv, const ImageView<std::uint8_t>& labels) const;

  /// Conservative pre-test of labelImage(): a colour with max channel v and d = max - min
  /// can only be labelled if v >= vMin and d >= (v * satK) >> 8 (a value/saturation cone),
  /// and, by the channel that is the maximum (green if g == v, else red if r == v):
  ///  - green: min(255, (r -sat b) + ((d * greenK) >> 8)) <= d. With r below g the hue lies
  ///    in 30..60 (yellow-green, e.g. grass) when r -sat b is a large share of d; greenK is
  ///    the most the labelled colours allow (0: no test);
  ///  - red: not both (g -sat b) > (d * redHueK) >> 8 and d < (v * redSatK) >> 8: towards
  ///    orange (g well above b) a second, tighter cone (e.g. sand, a pale orange; redSatK 0:
  ///    no test). It is tested wherever green is not the maximum: with blue the maximum
  ///    g -sat b is 0 and it cannot fail.
  /// configure() derives the numbers from the labelled colours and checks the SIMD test on
  /// every labelled colour; `enabled` is false if that check failed (never seen; then every
  /// pixel is looked up).
  struct PreTest {
    bool enabled = false;
    std::uint8_t vMin = 0;
    std::uint8_t satK = 0;
    std::uint8_t greenK = 0;
    std::uint8_t redHueK = 0;
    std::uint8_t redSatK = 0;
  };
  const PreTest& preTest() const { return preTest_; }
  /// Scalar twin of the pre-test (whatever `enabled` says).
  static bool preTestPasses(const PreTest& t, int r, int g, int b) {
    const int v = r > g ? (r > b ? r : b) : (g > b ? g : b);
    const int mn = r < g ? (r < b ? r : b) : (g < b ? g : b);
    const int d = v - mn;
    if (v < t.vMin || d < ((v * t.satK) >> 8)) return false;
    if (g == v) {
      const int sum = (r > b ? r - b : 0) + ((d * t.greenK) >> 8);
      return (sum < 255 ? sum : 255) <= d;
    }
    // Red or blue maximum: with blue g -sat b is 0, and the red limit never fails.
    return !((g > b ? g - b : 0) > ((d * t.redHueK) >> 8) && d < ((v * t.redSatK) >> 8));
  }
  /// The SIMD pre-test (as labelImage runs it) on 16 RGB pixels: bit k set if pixel k passes.
  std::uint32_t preTestMask16(const std::uint8_t* rgb48) const;
  /// The same on 32 pixels: the AVX2 test when wideSimd() is on, else two 16-pixel masks.
  std::uint32_t preTestMask32(const std::uint8_t* rgb96) const;

  /// Whether this CPU runs labelImage()'s AVX2 path (x86-64 builds only; checked once).
  static bool wideSimdSupported();
  /// Whether labelImage() takes the AVX2 path: on by default where it is supported. Both
  /// paths label every pixel alike; only their row spans and speed differ.
  bool wideSimd() const { return wide_; }
  /// Turns the AVX2 path off (or back on where supported), e.g. to test or time the other.
  void setWideSimd(bool on) { wide_ = on && wideSupported_; }

  int classCount() const { return classCount_; }
  /// Fraction of cells that own a block (lie on a box boundary).
  double mixedCellFraction() const { return static_cast<double>(mixedCells_) / 32768.0; }
  /// Bytes of the RGB lookup table alone (what labelImage() reads).
  std::size_t rgbTableBytes() const { return blocks_.size() + sizeof cellBase_; }
  /// Bytes of the lookup tables.
  std::size_t tableBytes() const {
    return blocks_.size() + sizeof cellBase_ + yuvBlocks_.size() + sizeof yuvCellBase_;
  }
  /// Fraction of cells of the (Y, U, V) table that own a block.
  double yuvMixedCellFraction() const { return static_cast<double>(yuvMixedCells_) / 32768.0; }

private:
  std::uint64_t hueBits_[180] = {};
  std::uint64_t satBits_[256] = {};
  std::uint64_t valBits_[256] = {};
  std::uint8_t boxLabel_[kMaxBoxes] = {};
  std::uint32_t cellBase_[32768] = {};  ///< offset of each cell's block in blocks_ (block * 512)
  std::vector<std::uint8_t> blocks_ = std::vector<std::uint8_t>(512, 0);  ///< 512 labels a block
  std::uint32_t yuvCellBase_[32768] = {};  ///< the same over (Y, U, V), for labelYuyvImage()
  std::vector<std::uint8_t> yuvBlocks_ = std::vector<std::uint8_t>(512, 0);
  PreTest preTest_;
  int classCount_ = 0;
  int mixedCells_ = 0;
  int yuvMixedCells_ = 0;
  bool wideSupported_ = wideSimdSupported();
  bool wide_ = wideSupported_;

  void configurePreTest();
};

}  // namespace cuboid
