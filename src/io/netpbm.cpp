// SPDX-License-Identifier: MIT
// Netpbm P5/P6 header parsing, decoding into preallocated views, and encoding.
#include "io/netpbm.h"

#include <cstring>

// Format reference: the Netpbm pages (netpbm.sourceforge.net/doc/ppm.html, pgm.html):
// magic, whitespace, width, whitespace, height, whitespace, maxval, ONE whitespace byte, then
// the raster; samples above 255 take two bytes, most significant first. Only the binary
// kinds P5 and P6 are read, since that is what a recording holds (../shared/RECORDING.md).
// Decoding works on a caller's byte span into a caller's image, so it never allocates and
// ReplaySource can use it inside the frame loop.

namespace cuboid::io {
namespace {

// Largest width or height we accept: bounds every size computation (32768^2 * 6 bytes
// fits easily in size_t) and keeps a hostile header from asking for a giant buffer.
constexpr int kMaxSide = 1 << 15;

bool isSpace(unsigned char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

// Skips whitespace and '#' comments (a comment runs to the end of the line, as the Netpbm
// format spec, netpbm.sourceforge.net/doc/pbm.html, allows anywhere between header fields).
void skipSpaceAndComments(ByteSpan b, std::size_t* pos) {
  while (*pos < b.size()) {
    if (isSpace(b[*pos])) {
      ++*pos;
    } else if (b[*pos] == '#') {
      while (*pos < b.size() && b[*pos] != '\n' && b[*pos] != '\r') ++*pos;
    } else {
      break;
    }
  }
}

// Reads one decimal header field in [1, maxValue]. Stops accumulating as soon as the value
// passes maxValue, so a 100-digit number cannot overflow.
Status readField(ByteSpan b, std::size_t* pos, const char* field, int maxValue, int* out) {
  skipSpaceAndComments(b, pos);
  if (*pos >= b.size())
    return Status::error(Errc::Truncated, "byte %zu: header ends before the %s", *pos, field);
  const std::size_t start = *pos;
  if (b[start] < '0' || b[start] > '9')
    return Status::error(Errc::InvalidArgument, "byte %zu: %s is not a decimal number", start, field);
  long long v = 0;
  while (*pos < b.size() && b[*pos] >= '0' && b[*pos] <= '9') {
    v = v * 10 + (b[*pos] - '0');
    if (v > maxValue)
      return Status::error(Errc::OutOfRange, "byte %zu: %s exceeds %d", start, field, maxValue);
    ++*pos;
  }
  if (v == 0) return Status::error(Errc::InvalidArgument, "byte %zu: %s is 0", start, field);
  *out = static_cast<int>(v);
  return Status::ok();
}

// Checks what decodePpm/decodePgm16 need: the magic, the maxval, the size against `out`,
// and a raster that is all there. Returns the offset of the raster in *dataOffset.
Status checkForDecode(ByteSpan bytes, char kind, int maxval, int bytesPerSample, int width, int height,
                      NetpbmHeader* header) {
  Result<NetpbmHeader> h = parseNetpbmHeader(bytes);
  if (!h.isOk()) return h.status();
  if (h->kind != kind)
    return Status::error(Errc::InvalidArgument, "byte 0: magic P%c, expected P%c", h->kind, kind);
  if (h->maxval != maxval)
    return Status::error(Errc::InvalidArgument, "maxval %d, expected %d", h->maxval, maxval);
  if (h->width != width || h->height != height)
    return Status::error(Errc::InvalidArgument, "size %dx%d differs from the expected %dx%d", h->width, h->height,
                         width, height);
  const std::size_t need = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
                           static_cast<std::size_t>(bytesPerSample) * (kind == '6' ? 3u : 1u);
  const std::size_t have = bytes.size() - h->dataOffset;
  if (have < need)
    return Status::error(Errc::Truncated, "byte %zu: raster needs %zu bytes, file has %zu", h->dataOffset, need, have);
  // A recording file holds one image. Extra bytes most often mean a header that ended in
  // "\r\n" (Windows tools): the raster would then be read one byte off, silently wrong.
  if (have > need)
    return Status::error(Errc::InvalidArgument, "byte %zu: raster needs %zu bytes, file has %zu (trailing data or a CRLF header)",
                         h->dataOffset, need, have);
  *header = h.value();
  return Status::ok();
}

// Writes "P<kind>\n<w> <h>\n<maxval>\n" without printf; returns its length.
std::size_t writeHeader(char kind, int width, int height, int maxval, unsigned char* out) {
  std::size_t n = 0;
  auto putInt = [&](int v) {
    char digits[12];
    int k = 0;
    do {
      digits[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v > 0);
    while (k > 0) out[n++] = static_cast<unsigned char>(digits[--k]);
  };
  out[n++] = 'P';
  out[n++] = static_cast<unsigned char>(kind);
  out[n++] = '\n';
  putInt(width);
  out[n++] = ' ';
  putInt(height);
  out[n++] = '\n';
  putInt(maxval);
  out[n++] = '\n';
  return n;
}

// Decimal digits of a positive int, for exact encoded sizes without printing.
std::size_t digitCount(int v) {
  std::size_t n = 1;
  while (v >= 10) {
    v /= 10;
    ++n;
  }
  return n;
}

// "P6\n" + width + ' ' + height + '\n' + maxval + '\n': the minimal header we write, the
// same bytes the realdata conversion wrote, so decode -> encode reproduces those files.
std::size_t headerSize(int width, int height, int maxval) {
  return 3 + digitCount(width) + 1 + digitCount(height) + 1 + digitCount(maxval) + 1;
}

bool validSize(int width, int height) { return width > 0 && height > 0 && width <= kMaxSide && height <= kMaxSide; }

}  // namespace

Result<NetpbmHeader> parseNetpbmHeader(ByteSpan bytes) {
  // Step 1: magic number. Only the binary kinds the recordings use (P5, P6).
  if (bytes.size() < 2) return Status::error(Errc::Truncated, "byte 0: file of %zu bytes has no Netpbm magic", bytes.size());
  if (bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '6')) {
    const unsigned char c0 = bytes[0], c1 = bytes[1];
    if (c0 >= 0x20 && c0 < 0x7f && c1 >= 0x20 && c1 < 0x7f)
      return Status::error(Errc::InvalidArgument, "byte 0: magic \"%c%c\" is not P5 or P6", c0, c1);
    return Status::error(Errc::InvalidArgument, "byte 0: magic 0x%02x 0x%02x is not P5 or P6", c0, c1);
  }
  NetpbmHeader h;
  h.kind = static_cast<char>(bytes[1]);
  std::size_t pos = 2;
  // The magic must be followed by whitespace or a comment, not glued to the width.
  if (pos < bytes.size() && !isSpace(bytes[pos]) && bytes[pos] != '#')
    return Status::error(Errc::InvalidArgument, "byte 2: no whitespace after the magic P%c", h.kind);
  // Step 2: width, height, maxval, each bounded while it is read.
  CUBOID_TRY(readField(bytes, &pos, "width", kMaxSide, &h.width));
  CUBOID_TRY(readField(bytes, &pos, "height", kMaxSide, &h.height));
  CUBOID_TRY(readField(bytes, &pos, "maxval", 65535, &h.maxval));
  // Step 3: exactly one whitespace byte separates maxval from the raster (the raster may
  // start with bytes that look like whitespace, so no more may be skipped).
  if (pos >= bytes.size()) return Status::error(Errc::Truncated, "byte %zu: header ends after the maxval", pos);
  if (!isSpace(bytes[pos]))
    return Status::error(Errc::InvalidArgument, "byte %zu: expected whitespace after the maxval", pos);
  h.dataOffset = pos + 1;
  return h;
}

Status decodePpm(ByteSpan bytes, const ImageView<Rgb8>& out) {
  NetpbmHeader h;
  CUBOID_TRY(checkForDecode(bytes, '6', 255, 1, out.width, out.height, &h));
  // Rgb8 is 3 packed bytes in R G B order, exactly a P6 row: one copy per row.
  const std::size_t rowBytes = static_cast<std::size_t>(out.width) * 3;
  const unsigned char* src = bytes.data() + h.dataOffset;
  for (int y = 0; y < out.height; ++y, src += rowBytes) std::memcpy(out.row(y), src, rowBytes);
  return Status::ok();
}

Status decodePgm16(ByteSpan bytes, const ImageView<std::uint16_t>& out) {
  NetpbmHeader h;
  CUBOID_TRY(checkForDecode(bytes, '5', 65535, 2, out.width, out.height, &h));
  // Netpbm stores 16-bit samples most significant byte first, whatever the host order.
  const unsigned char* src = bytes.data() + h.dataOffset;
  for (int y = 0; y < out.height; ++y) {
    std::uint16_t* row = out.row(y);
    for (int x = 0; x < out.width; ++x, src += 2) row[x] = static_cast<std::uint16_t>((src[0] << 8) | src[1]);
  }
  return Status::ok();
}

std::size_t ppmEncodedSize(int width, int height) {
  if (!validSize(width, height)) return 0;
  return headerSize(width, height, 255) + static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3;
}

std::size_t pgm16EncodedSize(int width, int height) {
  if (!validSize(width, height)) return 0;
  return headerSize(width, height, 65535) + static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 2;
}

// Encoders refuse (return 0) rather than write a partial file when the buffer is short.
std::size_t encodePpm(const ImageView<const Rgb8>& image, MutableByteSpan out) {
  const std::size_t need = ppmEncodedSize(image.width, image.height);
  if (need == 0 || image.data == nullptr || out.size() < need) return 0;
  std::size_t n = writeHeader('6', image.width, image.height, 255, out.data());
  const std::size_t rowBytes = static_cast<std::size_t>(image.width) * 3;
  for (int y = 0; y < image.height; ++y, n += rowBytes) std::memcpy(out.data() + n, image.row(y), rowBytes);
  return n;
}

std::size_t encodePgm16(const ImageView<const std::uint16_t>& image, MutableByteSpan out) {
  const std::size_t need = pgm16EncodedSize(image.width, image.height);
  if (need == 0 || image.data == nullptr || out.size() < need) return 0;
  std::size_t n = writeHeader('5', image.width, image.height, 65535, out.data());
  unsigned char* dst = out.data() + n;
  for (int y = 0; y < image.height; ++y) {
    const std::uint16_t* row = image.row(y);
    for (int x = 0; x < image.width; ++x) {
      *dst++ = static_cast<unsigned char>(row[x] >> 8);
      *dst++ = static_cast<unsigned char>(row[x] & 0xFF);
    }
  }
  return need;
}

}  // namespace cuboid::io
