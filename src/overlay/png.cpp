// SPDX-License-Identifier: MIT
// PNG encoding with stored (uncompressed) deflate blocks.
#include "overlay/png.h"

#include <cstdint>
#include <cstring>

namespace cuboid::overlay {
namespace {

constexpr std::size_t kMaxStoredBlock = 65535;  // RFC 1951 sec. 3.2.4: LEN is 16 bits

struct CrcTable {
  std::uint32_t v[256];
  CrcTable() : v() {
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      v[n] = c;
    }
  }
};

const CrcTable& crcTable() {
  static const CrcTable table;
  return table;
}

class Writer {
public:
  explicit Writer(MutableByteSpan out) : out_(out) {}
  void byte(std::size_t b) { out_[pos_++] = static_cast<unsigned char>(b & 0xFF); }
  void be32(std::uint32_t v) {
    byte(v >> 24);
    byte((v >> 16) & 0xFF);
    byte((v >> 8) & 0xFF);
    byte(v & 0xFF);
  }
  void bytes(const void* p, std::size_t n) {
    std::memcpy(out_.data() + pos_, p, n);
    pos_ += n;
  }
  std::size_t pos() const { return pos_; }
  unsigned char* at(std::size_t p) { return out_.data() + p; }

private:
  MutableByteSpan out_;
  std::size_t pos_ = 0;
};

}  // namespace

std::uint32_t crc32(const unsigned char* data, std::size_t size, std::uint32_t crc) {
  const CrcTable& t = crcTable();
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = t.v[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

std::size_t pngEncodedSize(int width, int height) {
  if (width <= 0 || height <= 0) return 0;
  const std::size_t raw = (static_cast<std::size_t>(width) * 3 + 1) * static_cast<std::size_t>(height);
  const std::size_t blocks = (raw + kMaxStoredBlock - 1) / kMaxStoredBlock;
  // signature + IHDR + IDAT(zlib header, blocks of 5-byte headers, adler) + IEND
  return 8 + 25 + (12 + 2 + blocks * 5 + raw + 4) + 12;
}

std::size_t encodePng(const ImageView<const Rgb8>& image, MutableByteSpan out) {
  const std::size_t need = pngEncodedSize(image.width, image.height);
  if (need == 0 || out.size() < need) return 0;
  Writer w(out);
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  w.bytes(kSignature, 8);

  // IHDR: width, height, bit depth 8, colour type 2 (RGB), deflate, filter 0, no interlace.
  w.be32(13);
  const std::size_t ihdr = w.pos();
  w.bytes("IHDR", 4);
  w.be32(static_cast<std::uint32_t>(image.width));
  w.be32(static_cast<std::uint32_t>(image.height));
  const unsigned char ihdrTail[5] = {8, 2, 0, 0, 0};
  w.bytes(ihdrTail, 5);
  w.be32(crc32(w.at(ihdr), w.pos() - ihdr));

  // IDAT: a zlib stream of stored blocks over the filtered rows (filter type 0 = none).
  const std::size_t raw = (static_cast<std::size_t>(image.width) * 3 + 1) * static_cast<std::size_t>(image.height);
  const std::size_t blocks = (raw + kMaxStoredBlock - 1) / kMaxStoredBlock;
  w.be32(static_cast<std::uint32_t>(2 + blocks * 5 + raw + 4));
  const std::size_t idat = w.pos();
  w.bytes("IDAT", 4);
  w.byte(0x78);  // CMF: deflate, 32 K window
  w.byte(0x01);  // FLG: no dictionary, check bits make 0x7801 divisible by 31
  std::uint32_t adlerA = 1, adlerB = 0;
  std::size_t left = raw, inBlock = 0;
  const std::size_t rowBytes = static_cast<std::size_t>(image.width) * 3;
  auto emit = [&](unsigned char b) {
    if (inBlock == 0) {
      const std::size_t len = left < kMaxStoredBlock ? left : kMaxStoredBlock;
      w.byte(left == len ? 1 : 0);  // BFINAL on the last block, BTYPE 00 (stored)
      w.byte(len & 0xFF);
      w.byte(len >> 8);
      w.byte(~len & 0xFF);
      w.byte((~len >> 8) & 0xFF);
      inBlock = len;
    }
    w.byte(b);
    adlerA = (adlerA + b) % 65521;  // RFC 1950 Adler-32
    adlerB = (adlerB + adlerA) % 65521;
    --inBlock;
    --left;
  };
  for (int y = 0; y < image.height; ++y) {
    emit(0);
    const auto* row = reinterpret_cast<const unsigned char*>(image.row(y));
    for (std::size_t i = 0; i < rowBytes; ++i) emit(row[i]);
  }
  w.be32((adlerB << 16) | adlerA);
  w.be32(crc32(w.at(idat), w.pos() - idat));

  w.be32(0);
  const std::size_t iend = w.pos();
  w.bytes("IEND", 4);
  w.be32(crc32(w.at(iend), 4));
  return w.pos();
}

}  // namespace cuboid::overlay
