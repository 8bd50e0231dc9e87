// SPDX-License-Identifier: MIT
// Minimal PNG encoder (8-bit RGB, stored deflate blocks): overlays a person can open anywhere.
#pragma once

#include <cstddef>

#include "cuboid/image_view.h"
#include "cuboid/span.h"

namespace cuboid::overlay {

/// Bytes encodePng() needs for a width x height RGB image.
std::size_t pngEncodedSize(int width, int height);

/// Encodes `image` as a PNG (colour type 2, no compression: deflate "stored" blocks, so the
/// encoder is small and allocation-free). Returns the bytes written, 0 if `out` is too small.
/// Layout per the PNG specification (W3C, 2003) and RFC 1950/1951 (zlib/deflate).
std::size_t encodePng(const ImageView<const Rgb8>& image, MutableByteSpan out);

/// CRC-32 (ISO-HDLC, reflected 0xEDB88320), as PNG chunks and the D435 tables use.
std::uint32_t crc32(const unsigned char* data, std::size_t size, std::uint32_t crc = 0);

}  // namespace cuboid::overlay
