// SPDX-License-Identifier: MIT
// Reciprocal tables of the integer HSV conversion, and whole-image converters.
#include "color/hsv.h"

namespace cuboid {
namespace detail {
namespace {

// Rounded fixed-point reciprocals; 12 fractional bits keep d * satDiv[v] below 2^21, so the
// per-pixel products never overflow 32 bits, and the table error (< 0.5 / 4096 relative)
// stays far below the +-1 tolerance of the contract.
constexpr HsvTables makeTables() {
  HsvTables t{};
  for (int i = 1; i < 256; ++i) {
    t.satDiv[i] = (255 * 4096 + i / 2) / i;
    t.hueDiv[i] = (30 * 4096 + i / 2) / i;
  }
  return t;
}

}  // namespace

const HsvTables kHsvTables = makeTables();

}  // namespace detail

void convertRgbToHsv(const ImageView<const Rgb8>& rgb, const ImageView<Hsv8>& hsv) {
  if (rgb.empty() || hsv.empty() || rgb.width != hsv.width || rgb.height != hsv.height) return;
  for (int y = 0; y < rgb.height; ++y) {
    const Rgb8* in = rgb.row(y);
    Hsv8* out = hsv.row(y);
    for (int x = 0; x < rgb.width; ++x) out[x] = rgbToHsv(in[x]);
  }
}

void convertYuyvToRgb(const ImageView<const std::uint8_t>& yuyv, const ImageView<Rgb8>& rgb) {
  if (yuyv.empty() || rgb.empty() || yuyv.width != rgb.width || yuyv.height != rgb.height || (yuyv.width & 1) != 0)
    return;
  for (int y = 0; y < yuyv.height; ++y) {
    const std::uint8_t* in = yuyv.row(y);
    Rgb8* out = rgb.row(y);
    // Each 4-byte group Y0 U Y1 V carries two pixels that share one chroma pair.
    for (int x = 0; x < yuyv.width; x += 2, in += 4) {
      out[x] = yuvToRgb(in[0], in[1], in[3]);
      out[x + 1] = yuvToRgb(in[2], in[1], in[3]);
    }
  }
}

}  // namespace cuboid
