// SPDX-License-Identifier: MIT
// Frame: one colour image and one depth image taken together, as the detector sees them.
#pragma once

#include <cstdint>

#include "cuboid/image_view.h"

namespace cuboid {

/// How the colour half of a Frame is stored.
enum class ColorFormat {
  Rgb8,  ///< `rgb` is set: 3 bytes a pixel, R G B (recordings)
  Yuyv,  ///< `yuyv` is set: YUV 4:2:2, 2 bytes a pixel, Y0 U Y1 V (the D435's colour stream)
};

/// A borrowed view of one frame: the detector reads it during process() and keeps nothing.
struct Frame {
  std::uint32_t number = 0;     ///< frame number (recording) or sequence (live)
  std::int64_t timestampUs = 0; ///< capture time, microseconds, any epoch; 0 if unknown
  ColorFormat colorFormat = ColorFormat::Rgb8;
  ImageView<const Rgb8> rgb;             ///< colour, when colorFormat == Rgb8
  ImageView<const std::uint8_t> yuyv;    ///< colour, when colorFormat == Yuyv; width in PIXELS
  ImageView<const std::uint16_t> depth;  ///< raw Z16 units; 0 = no depth
};

}  // namespace cuboid
