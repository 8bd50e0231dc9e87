// SPDX-License-Identifier: MIT
// PNG encoder: chunk CRCs, zlib framing and the pixels read back by an independent walk.
#include "overlay/png.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "alloc_guard.h"

namespace cuboid::overlay {
namespace {

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

// Decodes what encodePng writes (stored blocks only), checking every CRC and the Adler-32.
std::vector<unsigned char> decodeStored(const std::vector<unsigned char>& png, int* w, int* h) {
  std::vector<unsigned char> zlib, raw;
  std::size_t pos = 8;
  while (pos + 12 <= png.size()) {
    const std::uint32_t len = be32(&png[pos]);
    const unsigned char* type = &png[pos + 4];
    EXPECT_EQ(crc32(type, len + 4), be32(&png[pos + 8 + len])) << "chunk CRC";
    if (std::equal(type, type + 4, "IHDR")) {
      *w = static_cast<int>(be32(&png[pos + 8]));
      *h = static_cast<int>(be32(&png[pos + 12]));
    }
    if (std::equal(type, type + 4, "IDAT")) zlib.insert(zlib.end(), type + 4, type + 4 + len);
    pos += 12 + len;
  }
  EXPECT_EQ(pos, png.size());
  EXPECT_EQ((zlib[0] * 256 + zlib[1]) % 31, 0) << "zlib header check";
  std::size_t z = 2;
  for (;;) {
    const bool final = zlib[z] & 1;
    EXPECT_EQ(zlib[z] >> 1, 0) << "stored block";
    const std::size_t len = zlib[z + 1] | (zlib[z + 2] << 8);
    const std::size_t nlen = zlib[z + 3] | (zlib[z + 4] << 8);
    EXPECT_EQ(len ^ 0xFFFF, nlen);
    raw.insert(raw.end(), zlib.begin() + static_cast<long>(z + 5), zlib.begin() + static_cast<long>(z + 5 + len));
    z += 5 + len;
    if (final) break;
  }
  std::uint32_t a = 1, b = 0;
  for (unsigned char c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  EXPECT_EQ(be32(&zlib[z]), (b << 16) | a) << "adler32";
  return raw;
}

TEST(Png, CrcMatchesKnownValue) {
  const unsigned char text[] = "123456789";
  EXPECT_EQ(crc32(text, 9), 0xCBF43926u);  // the CRC-32 check value
}

TEST(Png, RoundTripsPixelsAcrossSeveralStoredBlocks) {
  Image<Rgb8> img(160, 150);  // 72,150 filtered bytes: two stored blocks
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x)
      img.at(x, y) = Rgb8{static_cast<std::uint8_t>(x), static_cast<std::uint8_t>(y), static_cast<std::uint8_t>(x ^ y)};
  std::vector<unsigned char> out(pngEncodedSize(160, 150));
  std::size_t n = 0;
  const std::size_t allocs = test::countAllocations(
      [&] { n = encodePng(static_cast<const Image<Rgb8>&>(img).view(), MutableByteSpan(out.data(), out.size())); });
  EXPECT_EQ(allocs, 0u);
  ASSERT_EQ(n, out.size());
  int w = 0, h = 0;
  const std::vector<unsigned char> raw = decodeStored(out, &w, &h);
  ASSERT_EQ(w, 160);
  ASSERT_EQ(h, 150);
  ASSERT_EQ(raw.size(), static_cast<std::size_t>((160 * 3 + 1) * 150));
  for (int y = 0; y < 150; ++y) {
    const unsigned char* row = &raw[static_cast<std::size_t>(y) * (160 * 3 + 1)];
    ASSERT_EQ(row[0], 0);
    for (int x = 0; x < 160; ++x) {
      ASSERT_EQ(row[1 + 3 * x], x);
      ASSERT_EQ(row[2 + 3 * x], y);
      ASSERT_EQ(row[3 + 3 * x], x ^ y);
    }
  }
}

TEST(Png, TooSmallBufferWritesNothing) {
  Image<Rgb8> img(4, 4);
  std::vector<unsigned char> out(pngEncodedSize(4, 4) - 1);
  EXPECT_EQ(encodePng(static_cast<const Image<Rgb8>&>(img).view(), MutableByteSpan(out.data(), out.size())), 0u);
  EXPECT_EQ(pngEncodedSize(0, 4), 0u);
}

}  // namespace
}  // namespace cuboid::overlay
