// SPDX-License-Identifier: MIT
// Netpbm P5/P6: header parsing, malformed input, decode without allocation, round trips.
#include "io/netpbm.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "alloc_guard.h"
#include "test_util.h"

namespace cuboid::io {
namespace {

using test::bytesOf;

// A deterministic test pattern (no RNG needed: distinct values everywhere).
Image<Rgb8> makeRgb(int w, int h) {
  Image<Rgb8> img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img.at(x, y) = Rgb8{static_cast<std::uint8_t>(x * 7 + y), static_cast<std::uint8_t>(y * 13 + 5),
                          static_cast<std::uint8_t>((x ^ y) & 0xFF)};
  return img;
}

Image<std::uint16_t> makeDepth(int w, int h) {
  Image<std::uint16_t> img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at(x, y) = static_cast<std::uint16_t>(x * 1031 + y * 257 + 1);
  return img;
}

std::vector<unsigned char> encode(const Image<Rgb8>& img) {
  std::vector<unsigned char> out(ppmEncodedSize(img.width(), img.height()));
  const std::size_t n = encodePpm(img.view(), MutableByteSpan(out.data(), out.size()));
  EXPECT_EQ(n, out.size());
  return out;
}

std::vector<unsigned char> encode(const Image<std::uint16_t>& img) {
  std::vector<unsigned char> out(pgm16EncodedSize(img.width(), img.height()));
  const std::size_t n = encodePgm16(img.view(), MutableByteSpan(out.data(), out.size()));
  EXPECT_EQ(n, out.size());
  return out;
}

TEST(Netpbm, HeaderWithComments) {
  const std::string file = "P5 # grey\n#another comment\n 3\t2 # w h\n65535\n" + std::string(12, '\x01');
  Result<NetpbmHeader> h = parseNetpbmHeader(bytesOf(file));
  ASSERT_TRUE(h.isOk()) << h.status().message();
  EXPECT_EQ(h->kind, '5');
  EXPECT_EQ(h->width, 3);
  EXPECT_EQ(h->height, 2);
  EXPECT_EQ(h->maxval, 65535);
  EXPECT_EQ(h->dataOffset, file.size() - 12);
}

TEST(Netpbm, DecodesCommentedHeaderFile) {
  std::string file = "P6\n# made by hand\n2 1\n255\n";
  file += std::string("\x01\x02\x03\xfa\xfb\xfc", 6);
  Image<Rgb8> img(2, 1);
  ASSERT_TRUE(decodePpm(bytesOf(file), img.view()).isOk());
  EXPECT_EQ(img.at(0, 0).r, 1);
  EXPECT_EQ(img.at(1, 0).b, 0xfc);
}

TEST(Netpbm, RejectsWrongMagic) {
  EXPECT_ERROR_HAS(parseNetpbmHeader(bytesOf("P3\n2 2\n255\n")).status(), "byte 0", "magic \"P3\"");
  EXPECT_ERROR_HAS(parseNetpbmHeader(bytesOf("\x89PNG....")).status(), "byte 0", "magic 0x89 0x50");
  EXPECT_ERROR_HAS(parseNetpbmHeader(bytesOf("P")).status(), "byte 0", "no Netpbm magic");
  EXPECT_ERROR_HAS(parseNetpbmHeader(bytesOf("P640 480 255\n")).status(), "byte 2", "no whitespace after the magic");
}

TEST(Netpbm, RejectsTruncatedHeader) {
  Result<NetpbmHeader> h = parseNetpbmHeader(bytesOf("P6\n640 "));
  EXPECT_EQ(h.status().code(), Errc::Truncated);
  EXPECT_ERROR_HAS(h.status(), "byte 7", "header ends before the height");
  EXPECT_ERROR_HAS(parseNetpbmHeader(bytesOf("P6\n640 480 255")).status(), "byte 14", "header ends after the maxval");
  EXPECT_ERROR_HAS(parseNetpbmHeader(bytesOf("P6 # only a comment")).status(), "header ends before the width");
}

TEST(Netpbm, RejectsHugeAndNonNumericFields) {
  Result<NetpbmHeader> h = parseNetpbmHeader(bytesOf("P6\n99999999999999999999999999 2\n255\n"));
  EXPECT_EQ(h.status().code(), Errc::OutOfRange);
  EXPECT_ERROR_HAS(h.status(), "byte 3", "width exceeds 32768");
  EXPECT_ERROR_HAS(parseNetpbmHeader(bytesOf("P5\n2 40000\n255\n")).status(), "height exceeds 32768");
  EXPECT_ERROR_HAS(parseNetpbmHeader(bytesOf("P5\n2 2\n65536\n")).status(), "maxval exceeds 65535");
  EXPECT_ERROR_HAS(parseNetpbmHeader(bytesOf("P5\n-2 2\n255\n")).status(), "byte 3", "width is not a decimal number");
  EXPECT_ERROR_HAS(parseNetpbmHeader(bytesOf("P5\n0 2\n255\n")).status(), "width is 0");
  EXPECT_ERROR_HAS(parseNetpbmHeader(bytesOf("P5\n2 2\n255x")).status(), "expected whitespace after the maxval");
}

TEST(Netpbm, RejectsWrongKindAndMaxval) {
  Image<Rgb8> rgb(2, 2);
  Image<std::uint16_t> depth(2, 2);
  const std::string p5 = "P5\n2 2\n65535\n" + std::string(8, '\0');
  EXPECT_ERROR_HAS(decodePpm(bytesOf(p5), rgb.view()), "magic P5, expected P6");
  const std::string p6max = "P6\n2 2\n1023\n" + std::string(24, '\0');
  EXPECT_ERROR_HAS(decodePpm(bytesOf(p6max), rgb.view()), "maxval 1023, expected 255");
  const std::string p5max = "P5\n2 2\n255\n" + std::string(4, '\0');
  EXPECT_ERROR_HAS(decodePgm16(bytesOf(p5max), depth.view()), "maxval 255, expected 65535");
}

TEST(Netpbm, RejectsSizeMismatchAndTruncatedRaster) {
  Image<std::uint16_t> depth(3, 2);
  const std::string other = "P5\n2 2\n65535\n" + std::string(8, '\0');
  EXPECT_ERROR_HAS(decodePgm16(bytesOf(other), depth.view()), "size 2x2 differs from the expected 3x2");
  const std::string shortRaster = "P5\n3 2\n65535\n" + std::string(11, '\0');
  const Status s = decodePgm16(bytesOf(shortRaster), depth.view());
  EXPECT_EQ(s.code(), Errc::Truncated);
  EXPECT_ERROR_HAS(s, "byte 13", "raster needs 12 bytes, file has 11");
}

TEST(Netpbm, RejectsTrailingDataAndCrlfHeaders) {
  Image<Rgb8> rgb(2, 1);
  // "255\r\n": the '\n' would be read as the first raster byte; the size check catches it.
  const std::string crlf = "P6\r\n2 1\r\n255\r\n" + std::string(6, '\x10');
  const Status s = decodePpm(bytesOf(crlf), rgb.view());
  EXPECT_EQ(s.code(), Errc::InvalidArgument);
  EXPECT_ERROR_HAS(s, "byte 13", "raster needs 6 bytes, file has 7", "CRLF");
}

TEST(Netpbm, DepthIsBigEndian) {
  const std::string file = std::string("P5\n2 1\n65535\n") + std::string("\x12\x34\xff\x00", 4);
  Image<std::uint16_t> depth(2, 1);
  ASSERT_TRUE(decodePgm16(bytesOf(file), depth.view()).isOk());
  EXPECT_EQ(depth.at(0, 0), 0x1234);
  EXPECT_EQ(depth.at(1, 0), 0xff00);
}

TEST(Netpbm, RoundTripIsByteIdentical) {
  const Image<Rgb8> rgb = makeRgb(37, 11);  // odd width: rows are padded in memory, not in the file
  const std::vector<unsigned char> f1 = encode(rgb);
  Image<Rgb8> back(37, 11);
  ASSERT_TRUE(decodePpm(ByteSpan(f1.data(), f1.size()), back.view()).isOk());
  EXPECT_EQ(encode(back), f1);
  EXPECT_EQ(std::memcmp(back.row(10), rgb.row(10), 37 * 3), 0);

  const Image<std::uint16_t> depth = makeDepth(13, 7);
  const std::vector<unsigned char> g1 = encode(depth);
  Image<std::uint16_t> dback(13, 7);
  ASSERT_TRUE(decodePgm16(ByteSpan(g1.data(), g1.size()), dback.view()).isOk());
  EXPECT_EQ(encode(dback), g1);
  EXPECT_EQ(dback.at(12, 6), depth.at(12, 6));
}

TEST(Netpbm, EncodedHeaderAndSizes) {
  const Image<std::uint16_t> depth = makeDepth(848, 480);
  const std::vector<unsigned char> f = encode(depth);
  EXPECT_EQ(std::string(f.begin(), f.begin() + 17), "P5\n848 480\n65535\n");
  EXPECT_EQ(f.size(), 17u + 848u * 480u * 2u);
  EXPECT_EQ(ppmEncodedSize(0, 5), 0u);
  EXPECT_EQ(ppmEncodedSize(40000, 5), 0u);
  unsigned char small[10];
  EXPECT_EQ(encodePgm16(depth.view(), MutableByteSpan(small, sizeof small)), 0u);
}

TEST(Netpbm, DecodeAndEncodeDoNotAllocate) {
  const Image<Rgb8> rgb = makeRgb(64, 48);
  const Image<std::uint16_t> depth = makeDepth(64, 48);
  const std::vector<unsigned char> fr = encode(rgb), fd = encode(depth);
  Image<Rgb8> rgbOut(64, 48);
  Image<std::uint16_t> depthOut(64, 48);
  std::vector<unsigned char> buf(fr.size() + fd.size());
  bool ok = true;
  const std::size_t allocations = test::countAllocations([&] {
    for (int i = 0; i < 10; ++i) {
      ok = ok && decodePpm(ByteSpan(fr.data(), fr.size()), rgbOut.view()).isOk();
      ok = ok && decodePgm16(ByteSpan(fd.data(), fd.size()), depthOut.view()).isOk();
      ok = ok && encodePpm(rgbOut.view().asConst(), MutableByteSpan(buf.data(), buf.size())) == fr.size();
      ok = ok && encodePgm16(depthOut.view().asConst(), MutableByteSpan(buf.data(), buf.size())) == fd.size();
      // The error path must not allocate either (Status is inline).
      ok = ok && !decodePpm(ByteSpan(fd.data(), fd.size()), rgbOut.view()).isOk();
    }
  });
  EXPECT_TRUE(ok);
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace cuboid::io
