// SPDX-License-Identifier: MIT
// RGB -> HSV (OpenCV 8-bit scale) and YUYV (BT.601) -> RGB, integer fast paths.
#pragma once

#include <cstdint>

#include "cuboid/image_view.h"

namespace cuboid {

/// One HSV pixel on OpenCV's 8-bit scale: h in 0..179 (degrees / 2), s and v in 0..255.
struct Hsv8 {
  std::uint8_t h = 0, s = 0, v = 0;
};

namespace detail {
/// Fixed-point reciprocal tables (12 fractional bits), built at compile time:
/// kSatDiv[v] = round(255 * 4096 / v), kHueDiv[d] = round(30 * 4096 / d); entry 0 is 0.
struct HsvTables {
  std::int32_t satDiv[256];
  std::int32_t hueDiv[256];
};
extern const HsvTables kHsvTables;
}  // namespace detail

/// RGB -> HSV by the standard formula (V = max, S = 255 (max-min)/max, H from the max
/// channel, 30 units per 60 degrees), in integer arithmetic. Agrees with the double formula
/// within 1 in each channel (hue circularly) for every one of the 2^24 inputs (hsv_test).
/// Grey (max == min) has h = 0, s = 0; black has s = 0. Ties in the max channel pick R, then G.
inline Hsv8 rgbToHsv(int r, int g, int b) {
  const int v = r > g ? (r > b ? r : b) : (g > b ? g : b);
  const int mn = r < g ? (r < b ? r : b) : (g < b ? g : b);
  const int d = v - mn;
  const int s = (d * detail::kHsvTables.satDiv[v] + 2048) >> 12;
  // Numerator and offset of the sector whose channel is the maximum (branch-free selects).
  const bool isR = v == r;
  const bool isG = !isR && v == g;
  const int num = isR ? g - b : (isG ? b - r : r - g);
  const int off = isR ? 0 : (isG ? 60 : 120);
  int hFix = off * 4096 + num * detail::kHsvTables.hueDiv[d];
  hFix += hFix < 0 ? 180 * 4096 : 0;
  int h = (hFix + 2048) >> 12;
  h -= h >= 180 ? 180 : 0;
  return Hsv8{static_cast<std::uint8_t>(h), static_cast<std::uint8_t>(s), static_cast<std::uint8_t>(v)};
}
inline Hsv8 rgbToHsv(Rgb8 p) { return rgbToHsv(p.r, p.g, p.b); }

/// One YUV sample (BT.601 "studio swing": Y 16..235, U/V 16..240 around 128) -> RGB 0..255,
/// the conversion librealsense applies to the D435's YUYV colour stream
/// (lrs: src/proc/color-formats-converter.cpp, convert_yuv_to_rgb: 298/409/100/208/516 / 256).
/// R = 1.164383 (Y-16) + 1.596027 (V-128); G = 1.164383 (Y-16) - 0.391762 (U-128) - 0.812968 (V-128);
/// B = 1.164383 (Y-16) + 2.017232 (U-128); 16 fractional bits, rounded, clamped to 0..255.
/// Agrees with the double formula within 1 for every (Y, U, V) (hsv_test).
namespace detail {
/// The BT.601 coefficients of yuvToRgb in 16-bit fixed point (ClassTable's YUYV path uses
/// the same ones): luma 1.164383, V->R 1.596027, U->G 0.391762, V->G 0.812968, U->B 2.017232.
constexpr int kYuvLuma = 76309, kYuvVr = 104597, kYuvUg = 25675, kYuvVg = 53279, kYuvUb = 132201;
constexpr int kYuvRound = 32768;
}  // namespace detail

inline Rgb8 yuvToRgb(int y, int u, int v) {
  const int c = detail::kYuvLuma * (y - 16) + detail::kYuvRound;
  const int du = u - 128, dv = v - 128;
  auto clampShift = [](int t) {
    t = t < 0 ? 0 : t;
    t = t > (255 << 16) ? (255 << 16) : t;
    return static_cast<std::uint8_t>(t >> 16);
  };
  return Rgb8{clampShift(c + detail::kYuvVr * dv), clampShift(c - detail::kYuvUg * du - detail::kYuvVg * dv),
              clampShift(c + detail::kYuvUb * du)};
}

/// Converts a whole image (debug output, tests). Sizes must match; nothing is allocated.
void convertRgbToHsv(const ImageView<const Rgb8>& rgb, const ImageView<Hsv8>& hsv);
/// YUYV (2 bytes a pixel: Y0 U Y1 V for each pixel pair; width even) -> RGB.
void convertYuyvToRgb(const ImageView<const std::uint8_t>& yuyv, const ImageView<Rgb8>& rgb);

}  // namespace cuboid
