// SPDX-License-Identifier: MIT
// ClassTable: box bit tables, the exact-by-construction cell tables, image labelling.
#include "color/class_table.h"

#include <algorithm>
#include <cstring>
#include <type_traits>
#include <unordered_map>

// CUBOID_CLASS_TABLE_SCALAR forces the scalar twin (to test it on a SIMD machine).
#if defined(CUBOID_CLASS_TABLE_SCALAR)
#elif defined(__SSE2__)
#include <emmintrin.h>
#define CUBOID_CLASS_TABLE_SSE2 1
// On x86-64 labelImage() has a second, wider path for CPUs with AVX2, chosen at run time
// (ClassTable::wideSimd()); CUBOID_CLASS_TABLE_NO_AVX2 leaves it out of the build.
#if !defined(CUBOID_CLASS_TABLE_NO_AVX2) && (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#include <immintrin.h>
#define CUBOID_CLASS_TABLE_AVX2 1
#endif
#elif defined(__ARM_NEON)
#include <arm_neon.h>
#define CUBOID_CLASS_TABLE_NEON 1
#endif

namespace cuboid {

namespace {

std::size_t uniformBlocks(std::size_t classes) { return classes + 1; }

// A two-level table over three 8-bit channels (a, b, c): cell (a >> 3) << 10 | (b >> 3) << 5 |
// (c >> 3) holds the offset of its 512-byte block, entry (a & 7) << 6 | (b & 7) << 3 | (c & 7)
// of which is labelOf(a, b, c). Blocks 0..uniform-1 hold one label each and are shared by
// the cells whose 512 labels agree; every other cell shares a block with the cells whose
// 512 labels are the same as its own. (Cells on one box boundary often are: with the default
// classes 4137 cells own none of the uniform blocks, but only 841 distinct blocks are needed,
// 0.42 MB instead of 2.1 MB, which fits in the L2 cache of the CPUs we run on.) An offset is
// block * 512, at most (32768 + 255) * 512, well inside 32 bits, so a look-up adds the
// in-block index without a shift. Returns the number of cells without a uniform block.
template <typename LabelOf>
int buildTwoLevel(std::size_t uniform, std::uint32_t* cellBase, std::vector<std::uint8_t>& blocks, LabelOf labelOf) {
  blocks.assign(uniform * 512, 0);
  for (std::size_t k = 0; k < uniform; ++k) std::memset(blocks.data() + k * 512, static_cast<int>(k), 512);
  // The distinct blocks so far, by a hash of their labels (FNV-1a); equal hashes are
  // compared in full. Only configure() runs this, so it may allocate.
  std::unordered_multimap<std::uint64_t, std::uint32_t> byHash;
  int mixed = 0;
  std::uint8_t cell[512];
  for (int i = 0; i < 32768; ++i) {
    const int a0 = (i >> 10) << 3, b0 = ((i >> 5) & 31) << 3, c0 = (i & 31) << 3;
    bool same = true;
    std::uint64_t hash = 0xcbf29ce484222325ull;
    for (int f = 0; f < 512; ++f) {
      cell[f] = labelOf(a0 + (f >> 6), b0 + ((f >> 3) & 7), c0 + (f & 7));
      same = same && cell[f] == cell[0];
      hash = (hash ^ cell[f]) * 0x100000001b3ull;
    }
    if (same) {
      cellBase[i] = std::uint32_t{cell[0]} << 9;
      continue;
    }
    ++mixed;
    std::uint32_t offset = 0;
    const auto range = byHash.equal_range(hash);
    for (auto it = range.first; it != range.second && offset == 0; ++it)
      if (std::memcmp(blocks.data() + it->second, cell, 512) == 0) offset = it->second;
    if (offset == 0) {
      offset = static_cast<std::uint32_t>(blocks.size());
      blocks.insert(blocks.end(), cell, cell + 512);
      byHash.emplace(hash, offset);
    }
    cellBase[i] = offset;
  }
  return mixed;
}

}  // namespace

Status ClassTable::configure(const std::vector<BrickClass>& classes) {
  if (classes.empty()) return Status::error(Errc::InvalidArgument, "classes: at least one brick class is needed");
  if (classes.size() > 254) return Status::error(Errc::InvalidArgument, "classes: %zu classes, at most 254", classes.size());
  std::memset(hueBits_, 0, sizeof hueBits_);
  std::memset(satBits_, 0, sizeof satBits_);
  std::memset(valBits_, 0, sizeof valBits_);
  std::memset(boxLabel_, 0, sizeof boxLabel_);

  // Step 1: one bit per box, boxes numbered class by class in configuration order. A pixel's
  // boxes are hue & sat & val bits; the lowest set bit is the first box of the first class
  // in configuration order, which is the documented overlap rule.
  int box = 0;
  for (std::size_t k = 0; k < classes.size(); ++k) {
    for (std::size_t b = 0; b < classes[k].hsv.size(); ++b) {
      const HsvBox& h = classes[k].hsv[b];
      if (box >= kMaxBoxes)
        return Status::error(Errc::Unsupported, "classes: more than %d HSV boxes in total (classes[%zu] (%s).hsv[%zu])",
                             kMaxBoxes, k, classes[k].name.c_str(), b);
      if (h.hMin < 0 || h.hMin > 180 || h.hMax < 0 || h.hMax > 180 || h.sMin < 0 || h.sMax > 255 || h.sMin > h.sMax ||
          h.vMin < 0 || h.vMax > 255 || h.vMin > h.vMax)
        return Status::error(Errc::OutOfRange,
                             "classes[%zu] (%s).hsv[%zu]: need 0<=h<=180, 0<=sMin<=sMax<=255, 0<=vMin<=vMax<=255", k,
                             classes[k].name.c_str(), b);
      const std::uint64_t bit = std::uint64_t{1} << box;
      // Hue wraps when hMin > hMax (red: 170..180 and 0..8). Hue 180 is the same angle as 0.
      for (int hue = 0; hue < 180; ++hue) {
        const bool in = h.hMin <= h.hMax ? (hue >= h.hMin && hue <= h.hMax) || (hue == 0 && h.hMax == 180)
                                         : (hue >= h.hMin || hue <= h.hMax);
        if (in) hueBits_[hue] |= bit;
      }
      for (int s = h.sMin; s <= h.sMax; ++s) satBits_[s] |= bit;
      for (int v = h.vMin; v <= h.vMax; ++v) valBits_[v] |= bit;
      boxLabel_[box] = static_cast<std::uint8_t>(k + 1);
      ++box;
    }
  }
  classCount_ = static_cast<int>(classes.size());

  // Step 2: the two-level table over RGB, every entry classifyRgb() of its colour.
  mixedCells_ = buildTwoLevel(uniformBlocks(classes.size()), cellBase_, blocks_,
                              [this](int r, int g, int b) { return classifyRgb(r, g, b); });
  // Step 2b: the same over (Y, U, V) for labelYuyvImage(), every entry labelYuv() of its
  // triple (BT.601 conversion, then the RGB table), so a YUYV pixel is one look-up as well.
  yuvMixedCells_ = buildTwoLevel(uniformBlocks(classes.size()), yuvCellBase_, yuvBlocks_,
                                 [this](int y, int u, int v) { return labelYuv(y, u, v); });
  configurePreTest();
  return Status::ok();
}


namespace {

// Per-channel split of the two-level index. cellFine[c] puts channel c's top five bits where
// labelRgb() puts them in the 15-bit cell index (low half) and its low three bits where they
// go in the 9-bit in-block index (bits 16..24). The three channels' fields never overlap, so
// the sum of one entry per channel is exactly (fine << 16) | cell: three loads from a 3 KiB
// table replace the eleven shifts, masks and ors that labelRgb() needs per pixel.
struct CellFineTables {
  std::uint32_t r[256], g[256], b[256];
};

constexpr CellFineTables makeCellFineTables() {
  CellFineTables t{};
  for (std::uint32_t c = 0; c < 256; ++c) {
    t.r[c] = ((c >> 3) << 10) | (((c & 7) << 6) << 16);
    t.g[c] = ((c >> 3) << 5) | (((c & 7) << 3) << 16);
    t.b[c] = (c >> 3) | ((c & 7) << 16);
  }
  return t;
}

constexpr CellFineTables kCellFine = makeCellFineTables();

// The label of one colour from the split index; equals ClassTable::labelRgb() (same cell,
// same in-block index). Table pointers are passed in as locals so that the byte stores of the
// caller, which may alias anything, do not force the compiler to reload them every pixel.
inline std::uint8_t lookupSum(const std::uint32_t* cellBase, const std::uint8_t* blocks, std::uint32_t s) {
  return blocks[cellBase[s & 0x7FFFu] + (s >> 16)];
}
inline std::uint8_t lookup(const std::uint32_t* cellBase, const std::uint8_t* blocks, std::uint32_t r,
                           std::uint32_t g, std::uint32_t b) {
  return lookupSum(cellBase, blocks, kCellFine.r[r] + kCellFine.g[g] + kCellFine.b[b]);
}
// labelImage() works on chunks of 16 pixels (48 bytes of RGB), in four steps per chunk:
//  1. loadChannels(): the 16 pixels' red, green and blue bytes in three vectors;
//  2. if the pre-test is on, maybeMask(): one bit per pixel that MAY be labelled. It is the
//     test "v >= vMin and d >= (v * satK) >> 8" on the pixel's max channel v and range
//     d = max - min, a value cone around the grey axis, and the two limits by hue of
//     ClassTable::PreTest (yellow-green and pale orange). A chunk whose mask is 0 is written
//     as 16 zeros; which chunks are tested is only a speed matter (see labelImage);
//  3. chunkIndices(): each pixel's cell index (r >> 3) << 10 | (g >> 3) << 5 | (b >> 3) in
//     cell[] and its in-block index (r & 7) << 6 | (g & 7) << 3 | (b & 7) in fine[], the two
//     numbers labelRgb() forms;
//  4. lookupChunk(): per pixel what remains is cellBase[cell] + fine, one byte read and one
//     byte store.
// The pre-test never rejects a labelled colour: configure() derives its numbers from the
// labelled colours themselves and then runs maybeMask() on every labelled colour, turning
// the pre-test off if any were rejected. The scalar twin preTestPasses() is the same test.
constexpr int kChunk = 16;

// The two indices of a chunk's pixels. (The compiler keeps them in vector registers and
// moves each out with a lane extract.)
struct ChunkIndices {
  alignas(16) std::uint16_t cell[kChunk];
  alignas(16) std::uint16_t fine[kChunk];
};
constexpr int kMaxBackoff = 16;  // chunks; chosen over 4 and 8 by callgrind on the synthetic sets

#if defined(CUBOID_CLASS_TABLE_SSE2)
struct Channels {
  __m128i r, g, b;
};

// SSE2 has no byte shuffle, so the three channels are separated with byte interleaves: one
// round maps the byte at position n (0..46) of the 48-byte chunk to position 2n mod 47
// (position 47 stays). After four rounds byte 3k + c (pixel k, channel c) sits at
// 16 * (3k + c) mod 47 = 16c + k, because 16 * 3 = 48 = 1 (mod 47): vector c holds
// channel c of pixels 0..15 in order.
inline Channels loadChannels(const std::uint8_t* in) {
  __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in));
  __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + 16));
  __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + 32));
  // (The high halves are moved down with pshufd, which, unlike unpackhi, leaves its source
  // intact: no register copies. Only the low eight bytes of each are read.)
  for (int round = 0; round < 4; ++round) {
    const __m128i aHi = _mm_shuffle_epi32(a, 0xEE), bHi = _mm_shuffle_epi32(b, 0xEE), cHi = _mm_shuffle_epi32(c, 0xEE);
    const __m128i a2 = _mm_unpacklo_epi8(a, bHi);
    const __m128i b2 = _mm_unpacklo_epi8(aHi, c);
    const __m128i c2 = _mm_unpacklo_epi8(b, cHi);
    a = a2;
    b = b2;
    c = c2;
  }
  return Channels{a, b, c};
}

inline __m128i bytes(int v) { return _mm_set1_epi8(static_cast<char>(v)); }

// 16 YUYV pixels (32 bytes, Y0 U Y1 V per pair): Y from the even bytes, U and V (bytes 1 and
// 3 of each pair) each repeated for both pixels of the pair.
inline Channels loadYuyv(const std::uint8_t* in) {
  const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in));
  const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + 16));
  const __m128i lowBytes = _mm_set1_epi16(0x00FF);
  const __m128i y = _mm_packus_epi16(_mm_and_si128(a, lowBytes), _mm_and_si128(b, lowBytes));
  const __m128i uv = _mm_packus_epi16(_mm_srli_epi16(a, 8), _mm_srli_epi16(b, 8));  // U V U V ...
  const __m128i u = _mm_and_si128(uv, lowBytes), v = _mm_srli_epi16(uv, 8);
  return Channels{y, _mm_or_si128(u, _mm_slli_epi16(u, 8)), _mm_or_si128(v, _mm_slli_epi16(v, 8))};
}

// The pre-test's numbers as vectors, formed once per image (broadcasts cost several
// instructions each). A factor k is held twice: k << 8 for the even bytes, k for the odd.
struct PreTestConsts {
  __m128i vMin;
  __m128i satK[2], greenK[2], redHueK[2], redSatK[2];
};
inline PreTestConsts preTestConsts(const ClassTable::PreTest& t) {
  const auto factor = [](std::uint8_t k, __m128i out[2]) {
    out[0] = _mm_set1_epi16(static_cast<short>(k << 8));
    out[1] = _mm_set1_epi16(static_cast<short>(k));
  };
  PreTestConsts c;
  c.vMin = bytes(t.vMin);
  factor(t.satK, c.satK);
  factor(t.greenK, c.greenK);
  factor(t.redHueK, c.redHueK);
  factor(t.redSatK, c.redSatK);
  return c;
}

// (x * k) >> 8 per byte, from x's even bytes and odd bytes (each in 16-bit lanes, the odd
// ones shifted up 8) through the unsigned high-half multiply; the products stay below 2^16.
inline __m128i mulShr8(__m128i evens, __m128i odds, const __m128i k[2]) {
  return _mm_or_si128(_mm_mulhi_epu16(evens, k[0]), _mm_slli_epi16(_mm_mulhi_epu16(odds, k[1]), 8));
}

// ClassTable::preTestPasses on 16 pixels. Unsigned "a < b" is "b -sat a != 0"; a byte of
// `fail` is non-zero where some part of the test fails.
inline std::uint32_t maybeMask(const Channels& p, const PreTestConsts& c) {
  const __m128i zero = _mm_setzero_si128(), lowBytes = _mm_set1_epi16(0x00FF);
  const __m128i v = _mm_max_epu8(_mm_max_epu8(p.r, p.g), p.b);
  const __m128i d = _mm_sub_epi8(v, _mm_min_epu8(_mm_min_epu8(p.r, p.g), p.b));
  const __m128i vEven = _mm_and_si128(v, lowBytes), vOdd = _mm_andnot_si128(lowBytes, v);
  const __m128i dEven = _mm_and_si128(d, lowBytes), dOdd = _mm_andnot_si128(lowBytes, d);
  __m128i fail = _mm_or_si128(_mm_subs_epu8(c.vMin, v), _mm_subs_epu8(mulShr8(vEven, vOdd, c.satK), d));
  // Most grey, dark and pale chunks fail the cone alone; the limits by hue are not needed then.
  if (_mm_movemask_epi8(_mm_cmpeq_epi8(fail, zero)) == 0) return 0;
  // Green maximum: (r -sat b) + (d * greenK) >> 8, saturated, over d.
  const __m128i isG = _mm_cmpeq_epi8(p.g, v);
  const __m128i greenSum = _mm_adds_epu8(_mm_subs_epu8(p.r, p.b), mulShr8(dEven, dOdd, c.greenK));
  fail = _mm_or_si128(fail, _mm_and_si128(isG, _mm_subs_epu8(greenSum, d)));
  // Red maximum (and not green): g -sat b over (d * redHueK) >> 8 and d under (v * redSatK) >> 8,
  // both where the minimum of the two excesses is non-zero. Where blue is the maximum g -sat b
  // is 0, so "not green" needs no test of red.
  const __m128i hueOver = _mm_subs_epu8(_mm_subs_epu8(p.g, p.b), mulShr8(dEven, dOdd, c.redHueK));
  const __m128i satUnder = _mm_subs_epu8(mulShr8(vEven, vOdd, c.redSatK), d);
  fail = _mm_or_si128(fail, _mm_andnot_si128(isG, _mm_min_epu8(hueOver, satUnder)));
  return static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(fail, zero)));
}

// The indices are built byte-wise, low and high byte of each 16-bit index apart, and joined
// by one interleave per half. SSE2 shifts 16-bit lanes only; every shift below is either
// applied to bytes masked so that no bit crosses into the neighbouring byte, or masked after.
inline void chunkIndices(const Channels& p, ChunkIndices& ix) {
  // cell = hi << 8 | lo with lo = (g5 & 7) << 5 | b5 and hi = r5 << 2 | g5 >> 3.
  const __m128i cellLo = _mm_or_si128(_mm_slli_epi16(_mm_and_si128(p.g, bytes(0x38)), 2),
                                      _mm_and_si128(_mm_srli_epi16(p.b, 3), bytes(0x1F)));
  const __m128i cellHi = _mm_or_si128(_mm_srli_epi16(_mm_and_si128(p.r, bytes(0xF8)), 1),
                                      _mm_and_si128(_mm_srli_epi16(p.g, 6), bytes(0x03)));
  // fine = hi << 8 | lo with lo = (r & 3) << 6 | (g & 7) << 3 | (b & 7) and hi = (r & 4) >> 2.
  const __m128i fineLo = _mm_or_si128(_mm_or_si128(_mm_slli_epi16(_mm_and_si128(p.r, bytes(3)), 6),
                                                   _mm_slli_epi16(_mm_and_si128(p.g, bytes(7)), 3)),
                                      _mm_and_si128(p.b, bytes(7)));
  const __m128i fineHi = _mm_srli_epi16(_mm_and_si128(p.r, bytes(4)), 2);
  _mm_store_si128(reinterpret_cast<__m128i*>(ix.cell), _mm_unpacklo_epi8(cellLo, cellHi));
  _mm_store_si128(reinterpret_cast<__m128i*>(ix.cell + 8), _mm_unpackhi_epi8(cellLo, cellHi));
  _mm_store_si128(reinterpret_cast<__m128i*>(ix.fine), _mm_unpacklo_epi8(fineLo, fineHi));
  _mm_store_si128(reinterpret_cast<__m128i*>(ix.fine + 8), _mm_unpackhi_epi8(fineLo, fineHi));
}

inline void storeZeros(std::uint8_t* out) { _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm_setzero_si128()); }
#elif defined(CUBOID_CLASS_TABLE_NEON)
// NEON loads the 16 pixels already split into channels.
using Channels = uint8x16x3_t;
inline Channels loadChannels(const std::uint8_t* in) { return vld3q_u8(in); }
// 16 YUYV pixels: vld4 splits even Y, U, odd Y, V; the zips put Y in pixel order and repeat
// U and V for both pixels of a pair.
inline Channels loadYuyv(const std::uint8_t* in) {
  const uint8x8x4_t q = vld4_u8(in);
  const uint8x8x2_t y = vzip_u8(q.val[0], q.val[2]), u = vzip_u8(q.val[1], q.val[1]), v = vzip_u8(q.val[3], q.val[3]);
  Channels p;
  p.val[0] = vcombine_u8(y.val[0], y.val[1]);
  p.val[1] = vcombine_u8(u.val[0], u.val[1]);
  p.val[2] = vcombine_u8(v.val[0], v.val[1]);
  return p;
}

// The pre-test's numbers as vectors, formed once per image.
struct PreTestConsts {
  uint8x16_t vMin;
  uint8x8_t satK, greenK, redHueK, redSatK;
};
inline PreTestConsts preTestConsts(const ClassTable::PreTest& t) {
  return PreTestConsts{vdupq_n_u8(t.vMin), vdup_n_u8(t.satK), vdup_n_u8(t.greenK), vdup_n_u8(t.redHueK),
                       vdup_n_u8(t.redSatK)};
}

// (x * k) >> 8 per byte: widening multiplies, then the high bytes.
inline uint8x16_t mulShr8(uint8x16_t x, uint8x8_t k) {
  return vcombine_u8(vshrn_n_u16(vmull_u8(vget_low_u8(x), k), 8), vshrn_n_u16(vmull_u8(vget_high_u8(x), k), 8));
}

// ClassTable::preTestPasses on 16 pixels (all-ones lanes where a pixel passes).
inline std::uint32_t maybeMask(const Channels& p, const PreTestConsts& t) {
  const uint8x16_t r = p.val[0], g = p.val[1], b = p.val[2];
  const uint8x16_t v = vmaxq_u8(vmaxq_u8(r, g), b);
  const uint8x16_t d = vsubq_u8(v, vminq_u8(vminq_u8(r, g), b));
  uint8x16_t ok = vandq_u8(vcgeq_u8(v, t.vMin), vcgeq_u8(d, mulShr8(v, t.satK)));
  // Most grey, dark and pale chunks fail the cone alone; the limits by hue are not needed then.
  if (vget_lane_u64(vreinterpret_u64_u8(vorr_u8(vget_low_u8(ok), vget_high_u8(ok))), 0) == 0) return 0;
  // Green maximum: (r -sat b) + (d * greenK) >> 8, saturated, over d.
  const uint8x16_t isG = vceqq_u8(g, v);
  const uint8x16_t greenSum = vqaddq_u8(vqsubq_u8(r, b), mulShr8(d, t.greenK));
  ok = vbicq_u8(ok, vandq_u8(isG, vcgtq_u8(greenSum, d)));
  // Red maximum (and not green): g -sat b over (d * redHueK) >> 8 and d under (v * redSatK) >> 8.
  // Where blue is the maximum g -sat b is 0, so "not green" needs no test of red.
  const uint8x16_t redFail =
      vandq_u8(vcgtq_u8(vqsubq_u8(g, b), mulShr8(d, t.redHueK)), vcltq_u8(d, mulShr8(v, t.redSatK)));
  ok = vbicq_u8(ok, vbicq_u8(redFail, isG));
  // One bit per pixel: lane k keeps bit k % 8 of its half, the halves are summed pairwise.
  static const std::uint8_t kBits[16] = {1, 2, 4, 8, 16, 32, 64, 128, 1, 2, 4, 8, 16, 32, 64, 128};
  const uint8x16_t bits = vandq_u8(ok, vld1q_u8(kBits));
  uint8x8_t sum = vpadd_u8(vget_low_u8(bits), vget_high_u8(bits));
  sum = vpadd_u8(sum, sum);
  sum = vpadd_u8(sum, sum);
  return static_cast<std::uint32_t>(vget_lane_u8(sum, 0)) | (static_cast<std::uint32_t>(vget_lane_u8(sum, 1)) << 8);
}

inline void chunkIndices(const Channels& p, ChunkIndices& ix) {
  const uint16x8_t top = vdupq_n_u16(0xF8), low = vdupq_n_u16(7);
  for (int half = 0; half < 2; ++half) {
    const uint16x8_t r = vmovl_u8(half == 0 ? vget_low_u8(p.val[0]) : vget_high_u8(p.val[0]));
    const uint16x8_t g = vmovl_u8(half == 0 ? vget_low_u8(p.val[1]) : vget_high_u8(p.val[1]));
    const uint16x8_t b = vmovl_u8(half == 0 ? vget_low_u8(p.val[2]) : vget_high_u8(p.val[2]));
    const uint16x8_t ci = vorrq_u16(vorrq_u16(vshlq_n_u16(vandq_u16(r, top), 7), vshlq_n_u16(vandq_u16(g, top), 2)),
                                    vshrq_n_u16(b, 3));
    const uint16x8_t fi = vorrq_u16(vorrq_u16(vshlq_n_u16(vandq_u16(r, low), 6), vshlq_n_u16(vandq_u16(g, low), 3)),
                                    vandq_u16(b, low));
    vst1q_u16(ix.cell + 8 * half, ci);
    vst1q_u16(ix.fine + 8 * half, fi);
  }
}

inline void storeZeros(std::uint8_t* out) { vst1q_u8(out, vdupq_n_u8(0)); }
#else
// Scalar twin of the SIMD steps, one pixel at a time.
struct Channels {
  std::uint8_t c[3][kChunk];
};
inline Channels loadChannels(const std::uint8_t* in) {
  Channels p;
  for (int k = 0; k < kChunk; ++k)
    for (int ch = 0; ch < 3; ++ch) p.c[ch][k] = in[3 * k + ch];
  return p;
}
inline Channels loadYuyv(const std::uint8_t* in) {
  Channels p;
  for (int k = 0; k < kChunk; ++k) {
    p.c[0][k] = in[2 * k];
    p.c[1][k] = in[4 * (k / 2) + 1];
    p.c[2][k] = in[4 * (k / 2) + 3];
  }
  return p;
}

using PreTestConsts = ClassTable::PreTest;
inline PreTestConsts preTestConsts(const ClassTable::PreTest& t) { return t; }

inline std::uint32_t maybeMask(const Channels& p, const PreTestConsts& t) {
  std::uint32_t mask = 0;
  for (int k = 0; k < kChunk; ++k)
    if (ClassTable::preTestPasses(t, p.c[0][k], p.c[1][k], p.c[2][k])) mask |= 1u << k;
  return mask;
}

inline void chunkIndices(const Channels& p, ChunkIndices& ix) {
  for (int k = 0; k < kChunk; ++k) {
    const std::uint32_t s = kCellFine.r[p.c[0][k]] + kCellFine.g[p.c[1][k]] + kCellFine.b[p.c[2][k]];
    ix.cell[k] = static_cast<std::uint16_t>(s & 0x7FFFu);
    ix.fine[k] = static_cast<std::uint16_t>(s >> 16);
  }
}

inline void storeZeros(std::uint8_t* out) { std::memset(out, 0, kChunk); }
#endif

// The labels of a chunk from its indices.
inline void lookupChunk(const ChunkIndices& ix, const std::uint32_t* cellBase, const std::uint8_t* blocks,
                        std::uint8_t* out) {
  for (int k = 0; k < kChunk; ++k) out[k] = blocks[cellBase[ix.cell[k]] + ix.fine[k]];
}

// A row's last pixels, from column x (fewer than a chunk), one look-up each, and the row's
// span: columns lo..hi looked up so far, widened to the tail's labelled pixels.
inline RowSpan finishRow(const std::uint8_t* in, std::uint8_t* out, int x, int w, const std::uint32_t* cellBase,
                         const std::uint8_t* blocks, int lo, int hi) {
  for (; x < w; ++x, in += 3) {
    out[x] = lookup(cellBase, blocks, in[0], in[1], in[2]);
    if (out[x] != 0) {
      lo = lo < x ? lo : x;
      hi = x + 1;
    }
  }
  return lo < hi ? RowSpan{lo, hi} : RowSpan{};
}


#if defined(CUBOID_CLASS_TABLE_AVX2)
// The AVX2 path: 32 pixels (96 bytes) a step, each 128-bit lane holding 16 of them, so the
// pre-test runs on twice the pixels per instruction. Every function here is compiled for
// AVX2 (target attribute) and only called after __builtin_cpu_supports("avx2"); the SSE2
// helpers above are inlined into them (and so VEX-encoded).
#define CUBOID_AVX2 __attribute__((target("avx2")))

// Byte shuffles that gather channel c of a lane's 16 pixels from its three 16-byte pieces:
// piece q holds bytes 16q..16q+15 of the lane's 48, pixel k's channel c is byte 3k + c, and
// an index of -128 writes 0 (pshufb), so the three shuffles of a channel are or-ed.
struct LaneShuffles {
  alignas(32) std::int8_t index[3][3][32];  // [channel][piece][byte of the 256-bit shuffle]
};
constexpr LaneShuffles makeLaneShuffles() {
  LaneShuffles s{};
  for (int c = 0; c < 3; ++c)
    for (int q = 0; q < 3; ++q)
      for (int lane = 0; lane < 2; ++lane)
        for (int k = 0; k < 16; ++k) {
          const int src = 3 * k + c - 16 * q;
          s.index[c][q][16 * lane + k] = static_cast<std::int8_t>(src >= 0 && src < 16 ? src : -128);
        }
  return s;
}
constexpr LaneShuffles kLaneShuffles = makeLaneShuffles();

struct Channels32 {
  __m256i r, g, b;
};

// The shuffles and the pre-test's numbers as 256-bit vectors, formed once per image.
struct WideConsts {
  __m256i shuffle[3][3];
  __m256i vMin;
  __m256i satK[2], greenK[2], redHueK[2], redSatK[2];
};
// A factor k twice, as preTestConsts() holds it: k << 8 for the even bytes, k for the odd.
CUBOID_AVX2 inline void factor(std::uint8_t k, __m256i out[2]) {
  out[0] = _mm256_set1_epi16(static_cast<short>(k << 8));
  out[1] = _mm256_set1_epi16(static_cast<short>(k));
}
CUBOID_AVX2 inline WideConsts wideConsts(const ClassTable::PreTest& t) {
  WideConsts c;
  for (int ch = 0; ch < 3; ++ch)
    for (int q = 0; q < 3; ++q)
      c.shuffle[ch][q] = _mm256_load_si256(reinterpret_cast<const __m256i*>(kLaneShuffles.index[ch][q]));
  c.vMin = _mm256_set1_epi8(static_cast<char>(t.vMin));
  factor(t.satK, c.satK);
  factor(t.greenK, c.greenK);
  factor(t.redHueK, c.redHueK);
  factor(t.redSatK, c.redSatK);
  return c;
}

// Bytes p[0..15] in lane 0 and p[48..63] in lane 1.
CUBOID_AVX2 inline __m256i loadLanes(const std::uint8_t* p) {
  const __m128i lo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  const __m128i hi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 48));
  return _mm256_inserti128_si256(_mm256_castsi128_si256(lo), hi, 1);
}

CUBOID_AVX2 inline Channels32 loadChannels32(const std::uint8_t* in, const WideConsts& c) {
  const __m256i a = loadLanes(in), b = loadLanes(in + 16), d = loadLanes(in + 32);
  __m256i ch[3];
  for (int k = 0; k < 3; ++k)
    ch[k] = _mm256_or_si256(_mm256_or_si256(_mm256_shuffle_epi8(a, c.shuffle[k][0]), _mm256_shuffle_epi8(b, c.shuffle[k][1])),
                            _mm256_shuffle_epi8(d, c.shuffle[k][2]));
  return Channels32{ch[0], ch[1], ch[2]};
}

CUBOID_AVX2 inline __m256i mulShr8(__m256i evens, __m256i odds, const __m256i k[2]) {
  return _mm256_or_si256(_mm256_mulhi_epu16(evens, k[0]), _mm256_slli_epi16(_mm256_mulhi_epu16(odds, k[1]), 8));
}

// maybeMask() on 32 pixels, the same operations on 256 bits: bit k for pixel k.
CUBOID_AVX2 inline std::uint32_t maybeMask32(const Channels32& p, const WideConsts& c) {
  const __m256i zero = _mm256_setzero_si256(), lowBytes = _mm256_set1_epi16(0x00FF);
  const __m256i v = _mm256_max_epu8(_mm256_max_epu8(p.r, p.g), p.b);
  const __m256i d = _mm256_sub_epi8(v, _mm256_min_epu8(_mm256_min_epu8(p.r, p.g), p.b));
  const __m256i vEven = _mm256_and_si256(v, lowBytes), vOdd = _mm256_andnot_si256(lowBytes, v);
  const __m256i dEven = _mm256_and_si256(d, lowBytes), dOdd = _mm256_andnot_si256(lowBytes, d);
  __m256i fail = _mm256_or_si256(_mm256_subs_epu8(c.vMin, v), _mm256_subs_epu8(mulShr8(vEven, vOdd, c.satK), d));
  if (_mm256_movemask_epi8(_mm256_cmpeq_epi8(fail, zero)) == 0) return 0;
  const __m256i isG = _mm256_cmpeq_epi8(p.g, v);
  const __m256i greenSum = _mm256_adds_epu8(_mm256_subs_epu8(p.r, p.b), mulShr8(dEven, dOdd, c.greenK));
  fail = _mm256_or_si256(fail, _mm256_and_si256(isG, _mm256_subs_epu8(greenSum, d)));
  const __m256i hueOver = _mm256_subs_epu8(_mm256_subs_epu8(p.g, p.b), mulShr8(dEven, dOdd, c.redHueK));
  const __m256i satUnder = _mm256_subs_epu8(mulShr8(vEven, vOdd, c.redSatK), d);
  fail = _mm256_or_si256(fail, _mm256_andnot_si256(isG, _mm256_min_epu8(hueOver, satUnder)));
  return static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(fail, zero)));
}

// Looks up the chunk at column x of the row `out` and widens the row's span lo..hi to it.
inline void lookUpChunkAt(const Channels& p, int x, std::uint8_t* out, ChunkIndices& ix, const std::uint32_t* cellBase,
                          const std::uint8_t* blocks, int& lo, int& hi) {
  lo = lo < x ? lo : x;
  hi = x + kChunk;
  chunkIndices(p, ix);
  lookupChunk(ix, cellBase, blocks, out + x);
}

CUBOID_AVX2 inline Channels laneOf(const Channels32& p, int lane) {
  if (lane == 0) return Channels{_mm256_castsi256_si128(p.r), _mm256_castsi256_si128(p.g), _mm256_castsi256_si128(p.b)};
  return Channels{_mm256_extracti128_si256(p.r, 1), _mm256_extracti128_si256(p.g, 1), _mm256_extracti128_si256(p.b, 1)};
}

// labelImage() with the pre-test on, AVX2: every 32-pixel step is tested (no backoff: the
// test costs half of what it does on 16 pixels, and a chunk it rejects costs no look-up),
// and of a step that passes, each half with a passing pixel is looked up as SSE2's chunks
// are. A row's last 16..31 pixels go through SSE2's chunk, the rest pixel by pixel. The
// span runs from the first looked-up half to the end of the last.
CUBOID_AVX2 void labelImageAvx2(const ImageView<const Rgb8>& rgb, const ImageView<std::uint8_t>& labels,
                                RowSpan* spans, const std::uint32_t* cellBase, const std::uint8_t* blocks,
                                const ClassTable::PreTest& pre) {
  const int w = rgb.width;
  const WideConsts wide = wideConsts(pre);
  const PreTestConsts consts = preTestConsts(pre);
  ChunkIndices ix;
  for (int y = 0; y < rgb.height; ++y) {
    const std::uint8_t* in = reinterpret_cast<const std::uint8_t*>(rgb.row(y));
    std::uint8_t* const out = labels.row(y);
    int lo = w, hi = 0, x = 0;
    for (; x + 2 * kChunk <= w; x += 2 * kChunk, in += 6 * kChunk) {
      const Channels32 p = loadChannels32(in, wide);
      const std::uint32_t m = maybeMask32(p, wide);
      if (m == 0) {
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x), _mm256_setzero_si256());
        continue;
      }
      for (int lane = 0; lane < 2; ++lane) {
        const int at = x + kChunk * lane;
        if (((m >> (kChunk * lane)) & 0xFFFFu) == 0) {
          storeZeros(out + at);
        } else {
          lookUpChunkAt(laneOf(p, lane), at, out, ix, cellBase, blocks, lo, hi);
        }
      }
    }
    if (x + kChunk <= w) {
      const Channels p = loadChannels(in);
      if (maybeMask(p, consts) == 0) {
        storeZeros(out + x);
      } else {
        lookUpChunkAt(p, x, out, ix, cellBase, blocks, lo, hi);
      }
      x += kChunk;
      in += 3 * kChunk;
    }
    const RowSpan span = finishRow(in, out, x, w, cellBase, blocks, lo, hi);
    if (spans != nullptr) spans[y] = span;
  }
}

CUBOID_AVX2 std::uint32_t preTestMask32Avx2(const std::uint8_t* rgb96, const ClassTable::PreTest& pre) {
  const WideConsts wide = wideConsts(pre);
  return maybeMask32(loadChannels32(rgb96, wide), wide);
}

bool cpuHasAvx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") != 0;
}
#else
bool cpuHasAvx2() { return false; }
#endif

}  // namespace

void ClassTable::configurePreTest() {
  // Step 3: the pre-test's parameters from the labelled colours: vMin is their smallest max
  // channel and satK the largest k with d >= v * k / 256 for all of them, so by construction
  // each passes "v >= vMin and d >= (v * satK) >> 8". Only cells with a labelled colour are
  // visited (a cell whose offset is 0 is uniformly unlabelled).
  // Every labelled colour, in table order; `visit(r, g, b)` returns false to stop.
  const auto forEachLabelled = [this](auto visit) {
    for (int i = 0; i < 32768; ++i) {
      if (cellBase_[i] == 0) continue;
      const int r0 = (i >> 10) << 3, g0 = ((i >> 5) & 31) << 3, b0 = (i & 31) << 3;
      for (int f = 0; f < 512; ++f) {
        if (blocks_[cellBase_[i] + static_cast<std::uint32_t>(f)] == 0) continue;
        if (!visit(r0 + (f >> 6), g0 + ((f >> 3) & 7), b0 + (f & 7))) return;
      }
    }
  };
  int vMin = 255, satK = 255;
  forEachLabelled([&](int r, int g, int b) {
    const int v = r > g ? (r > b ? r : b) : (g > b ? g : b);
    const int mn = r < g ? (r < b ? r : b) : (g < b ? g : b);
    vMin = v < vMin ? v : vMin;
    while ((v - mn) * 256 < satK * v) --satK;  // satK only decreases, to floor(256 d / v) at most
    return true;
  });
  // Step 3b: the limits by hue (PreTest). greenK is the largest k that every labelled colour
  // with g as its maximum passes (the sum only grows with k). For a labelled colour with r
  // as its maximum (and g below it, so d > 0), redSat is the largest k with (v * k) >> 8 <=
  // d, and redHue the smallest k with g -sat b <= (d * k) >> 8 (256: none); a threshold
  // redHueK below redHue puts the colour under the tighter cone, so redSatK may be at most
  // the least redSat of the colours with redHue > redHueK (a suffix minimum over redHue).
  // Of those pairs the one with the largest area (256 - redHueK) * (redSatK - satK) of the
  // (hue, saturation) plane it rejects is kept: a choice of speed only, as every pair is
  // passed by every labelled colour by construction.
  PreTest pre{true, static_cast<std::uint8_t>(vMin), static_cast<std::uint8_t>(satK), 255, 0, 0};
  int leastRedSat[257];
  for (int& k : leastRedSat) k = 255;
  forEachLabelled([&](int r, int g, int b) {
    const int v = r > g ? (r > b ? r : b) : (g > b ? g : b);
    const int mn = r < g ? (r < b ? r : b) : (g < b ? g : b);
    const int d = v - mn;
    if (g == v) {
      while (pre.greenK > 0 && !preTestPasses(pre, r, g, b)) --pre.greenK;
    } else if (r == v) {
      const int redSat = std::min(255, (256 * d + 255) / v);
      const int redHue = std::min(256, (256 * (g > b ? g - b : 0) + d - 1) / d);
      leastRedSat[redHue] = std::min(leastRedSat[redHue], redSat);
    }
    return true;
  });
  long bestArea = 0;
  int above = 255;  // the least redSat of the colours with redHue > k
  for (int k = 255; k >= 0; --k) {
    above = std::min(above, leastRedSat[k + 1]);
    const long area = static_cast<long>(256 - k) * (above - satK);
    if (area >= bestArea && above > satK) {  // >=: of equal areas the lower threshold
      bestArea = area;
      pre.redHueK = static_cast<std::uint8_t>(k);
      pre.redSatK = static_cast<std::uint8_t>(above);
    }
  }
  preTest_ = pre;
  // Step 4: the SIMD test itself (the code labelImage runs) on every labelled colour, `width`
  // at a time (a short last group padded with a labelled colour); one rejected colour turns
  // the pre-test off. `mask` maps 3 * width bytes of RGB to one bit a pixel.
  const auto passesAll = [&](int width, auto mask) {
    std::uint8_t chunk[6 * kChunk];
    const std::uint32_t all = width == 32 ? 0xFFFFFFFFu : (1u << width) - 1;
    int n = 0;
    bool ok = true;
    const auto flush = [&]() {
      for (int k = n; k < width; ++k) std::memcpy(chunk + 3 * k, chunk, 3);
      ok = ok && mask(chunk) == all;
      n = 0;
    };
    forEachLabelled([&](int r, int g, int b) {
      chunk[3 * n] = static_cast<std::uint8_t>(r);
      chunk[3 * n + 1] = static_cast<std::uint8_t>(g);
      chunk[3 * n + 2] = static_cast<std::uint8_t>(b);
      if (++n == width) flush();
      return ok;
    });
    if (ok && n > 0) flush();
    return ok;
  };
  const PreTestConsts consts = preTestConsts(preTest_);
  bool ok = passesAll(kChunk, [&](const std::uint8_t* rgb) { return maybeMask(loadChannels(rgb), consts); });
#if defined(CUBOID_CLASS_TABLE_AVX2)
  // ... and the AVX2 test where the CPU has it, 32 colours at a time.
  if (ok && wideSupported_)
    ok = passesAll(2 * kChunk, [&](const std::uint8_t* rgb) { return preTestMask32Avx2(rgb, preTest_); });
#endif
  preTest_.enabled = ok;
}

std::uint32_t ClassTable::preTestMask16(const std::uint8_t* rgb48) const {
  return maybeMask(loadChannels(rgb48), preTestConsts(preTest_));
}

std::uint32_t ClassTable::preTestMask32(const std::uint8_t* rgb96) const {
#if defined(CUBOID_CLASS_TABLE_AVX2)
  if (wide_) return preTestMask32Avx2(rgb96, preTest_);
#endif
  return preTestMask16(rgb96) | (preTestMask16(rgb96 + 3 * kChunk) << kChunk);
}

bool ClassTable::wideSimdSupported() { return cpuHasAvx2(); }

void ClassTable::labelImage(const ImageView<const Rgb8>& rgb, const ImageView<std::uint8_t>& labels,
                            RowSpan* spans) const {
  if (rgb.empty() || labels.empty() || rgb.width != labels.width || rgb.height != labels.height) return;
  const int w = rgb.width;
  const std::uint32_t* const cellBase = cellBase_;
  const std::uint8_t* const blocks = blocks_.data();
  const PreTest pre = preTest_;
  const PreTestConsts consts = preTestConsts(pre);
#if defined(CUBOID_CLASS_TABLE_AVX2)
  if (pre.enabled && wide_) {
    labelImageAvx2(rgb, labels, spans, cellBase, blocks, pre);
    return;
  }
#endif
  ChunkIndices ix;
  // Which chunks get the pre-test is a speed choice only: a chunk that is not tested, or
  // not rejected, is looked up, which is always exact. The test pays where whole chunks are
  // unlabelled (grey, dark or pale ground, and with the limits by hue grass and sand); where
  // it keeps failing (ground of a brick's hue, or near a brick) it is skipped for the next 1,
  // 2, 4, ... kMaxBackoff chunks after each failure, and the backoff is halved after each
  // rejection (a reset to 0 tested too many chunks where rejections are sparse).
  // A row's span (spans) is kept by the chunks that pass the pre-test, not per chunk: it runs
  // from the first looked-up chunk (lo; w while there is none) to the end of the last (hi),
  // which is a passing chunk or the end of the skips after one. Skips left over from the row
  // above are looked up from column 0. Rejected chunks are zero.
  // The pre-test's switch is resolved once, outside the loops (two instances of them).
  const auto labelRows = [&](auto preTestOn) {
    constexpr bool kPreTest = decltype(preTestOn)::value;
    int skip = 0, backoff = 0;
    for (int y = 0; y < rgb.height; ++y) {
      const std::uint8_t* in = reinterpret_cast<const std::uint8_t*>(rgb.row(y));
      std::uint8_t* const out = labels.row(y);
      int lo = w, hi = 0;
      if (!kPreTest) {
        lo = 0;
        hi = w;
      } else if (skip > 0) {
        lo = 0;
        hi = skip * kChunk;
      }
      // (The chunk loop steps a pointer only; the column is formed where a chunk passes.)
      std::uint8_t* o = out;
      std::uint8_t* const chunksEnd = out + (w - w % kChunk);
      for (; o != chunksEnd; o += kChunk, in += 3 * kChunk) {
        const Channels p = loadChannels(in);
        if constexpr (kPreTest) {
          if (skip > 0) {
            --skip;
          } else if (maybeMask(p, consts) == 0) {
            backoff >>= 1;
            storeZeros(o);
            continue;
          } else {
            backoff = backoff == 0 ? 1 : (backoff < kMaxBackoff ? 2 * backoff : kMaxBackoff);
            skip = backoff;
            const int x = static_cast<int>(o - out);
            lo = lo < x ? lo : x;
            hi = x + kChunk * (1 + skip);
          }
        }
        chunkIndices(p, ix);
        lookupChunk(ix, cellBase, blocks, o);
      }
      const int x = static_cast<int>(o - out);
      // (Skips may run on into the next row: hi stops at the tail.)
      const RowSpan span = finishRow(in, out, x, w, cellBase, blocks, lo, hi < x ? hi : x);
      if (spans != nullptr) spans[y] = span;
    }
  };
  if (pre.enabled) {
    labelRows(std::true_type{});
  } else {
    labelRows(std::false_type{});
  }
}

bool ClassTable::labelYuyvImage(const ImageView<const std::uint8_t>& yuyv,
                                const ImageView<std::uint8_t>& labels) const {
  if (yuyv.empty() || labels.empty() || yuyv.width != labels.width || yuyv.height != labels.height ||
      (yuyv.width & 1) != 0)
    return false;
  const int w = yuyv.width;
  const std::uint32_t* const cellBase = yuvCellBase_;
  const std::uint8_t* const blocks = yuvBlocks_.data();
  ChunkIndices ix;
  for (int y = 0; y < yuyv.height; ++y) {
    const std::uint8_t* in = yuyv.row(y);
    std::uint8_t* const out = labels.row(y);
    // The YUV table is indexed like the RGB one, with (Y, U, V) in the place of (R, G, B).
    int x = 0;
    for (; x + kChunk <= w; x += kChunk, in += 2 * kChunk) {
      chunkIndices(loadYuyv(in), ix);
      lookupChunk(ix, cellBase, blocks, out + x);
    }
    for (; x < w; x += 2, in += 4) {
      out[x] = lookup(cellBase, blocks, in[0], in[1], in[3]);
      out[x + 1] = lookup(cellBase, blocks, in[2], in[1], in[3]);
    }
  }
  return true;
}

}  // namespace cuboid
