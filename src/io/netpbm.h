// SPDX-License-Identifier: MIT
// Netpbm P6 (8-bit RGB) and P5 (16-bit big-endian) on byte spans, per ../shared/RECORDING.md.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cuboid/image_view.h"
#include "cuboid/span.h"
#include "cuboid/status.h"

namespace cuboid::io {

/// A parsed Netpbm header. Comments (# to end of line) are allowed between fields.
struct NetpbmHeader {
  char kind = 0;              ///< '5' (P5, grey) or '6' (P6, RGB)
  int width = 0, height = 0;  ///< pixels, > 0
  int maxval = 0;             ///< 1..65535
  std::size_t dataOffset = 0; ///< first byte of the raster
};

/// Parses the header. Errors (Truncated, InvalidArgument, OutOfRange) name the byte offset
/// and the field; numbers are bounded (no overflow, no giant sizes: at most 1<<15 a side).
Result<NetpbmHeader> parseNetpbmHeader(ByteSpan bytes);

/// Decodes a P6 maxval-255 image into `out`, which must already have the file's size;
/// a different size is an error naming both. The raster must be exactly width*height*3
/// bytes (short: Truncated; longer: InvalidArgument, e.g. a "\r\n" header). Does not allocate.
Status decodePpm(ByteSpan bytes, const ImageView<Rgb8>& out);
/// Decodes a P5 maxval-65535 image (2 bytes a sample, MSB first) into `out`. No allocation.
Status decodePgm16(ByteSpan bytes, const ImageView<std::uint16_t>& out);

/// Bytes needed to encode a width x height image (header included).
std::size_t ppmEncodedSize(int width, int height);
std::size_t pgm16EncodedSize(int width, int height);
/// Encodes into `out` (at least the size above); returns bytes written, 0 if `out` is too small.
std::size_t encodePpm(const ImageView<const Rgb8>& image, MutableByteSpan out);
std::size_t encodePgm16(const ImageView<const std::uint16_t>& image, MutableByteSpan out);

}  // namespace cuboid::io
