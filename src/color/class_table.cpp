// SPDX-License-Identifier: MIT
// ClassTable: box bit tables, the exact-by-construction cell tables, image labelling.
#include "color/class_table.h"

#include <cstring>

namespace cuboid {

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

  // Step 2: the two-level table. Blocks 0..classes hold one label each (uniform cells);
  // every cell whose 512 colours disagree gets its own block. Block indices are 16-bit, and
  // 32768 cells + 255 uniform blocks fit.
  const std::size_t uniformBlocks = classes.size() + 1;
  blocks_.assign(uniformBlocks * 512, 0);
  for (std::size_t k = 0; k < uniformBlocks; ++k)
    std::memset(blocks_.data() + k * 512, static_cast<int>(k), 512);
  mixedCells_ = 0;
  std::uint8_t cell[512];
  for (int i = 0; i < 32768; ++i) {
    const int r0 = (i >> 10) << 3, g0 = ((i >> 5) & 31) << 3, b0 = (i & 31) << 3;
    bool uniform = true;
    for (int f = 0; f < 512; ++f) {
      cell[f] = classifyRgb(r0 + (f >> 6), g0 + ((f >> 3) & 7), b0 + (f & 7));
      uniform = uniform && cell[f] == cell[0];
    }
    if (uniform) {
      cellBlock_[i] = cell[0];
      continue;
    }
    cellBlock_[i] = static_cast<std::uint16_t>(blocks_.size() / 512);
    blocks_.insert(blocks_.end(), cell, cell + 512);
    ++mixedCells_;
  }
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

// YUYV: yuvToRgb's clamp to 0..255 folded into the per-channel tables. A channel's
// fixed-point value t (before clamping) is shifted up by kClampBias << 16 so that it is
// never negative; then (t >> 16) - kClampBias is floor(t / 65536), and clamping that to
// 0..255 is exactly yuvToRgb's "clamp t to [0, 255 << 16], then >> 16". The tables hold
// kCellFine's entry of the clamped value, so a YUV pixel costs three adds, three shifts
// and three small-table reads instead of a multiply and six compares.
constexpr int kClampBias = 512;
constexpr int kLumaMin = detail::kYuvLuma * (0 - 16) + detail::kYuvRound + (kClampBias << 16);
constexpr int kLumaMax = detail::kYuvLuma * (255 - 16) + detail::kYuvRound + (kClampBias << 16);
constexpr int kClampEntries = ((kLumaMax + detail::kYuvUb * 127) >> 16) + 1;
// The extremes of each channel's biased value stay positive and inside 32 bits and the tables.
static_assert(kLumaMin - detail::kYuvUb * 128 > 0, "bias too small: U->B term can go negative");
static_assert(kLumaMin - detail::kYuvVr * 128 > 0, "bias too small: V->R term can go negative");
static_assert(kLumaMin - detail::kYuvUg * 127 - detail::kYuvVg * 127 > 0, "bias too small: G terms");
static_assert(kLumaMax + detail::kYuvUb * 127 < (1 << 30), "overflow");
static_assert(kLumaMax + detail::kYuvVr * 127 < (kClampEntries << 16), "R beyond the table");
static_assert(kLumaMax + detail::kYuvUg * 128 + detail::kYuvVg * 128 < (kClampEntries << 16), "G beyond the table");

struct YuvTables {
  std::int32_t luma[256];  ///< biased luma term of every Y
  std::uint32_t r[kClampEntries], g[kClampEntries], b[kClampEntries];
};

constexpr YuvTables makeYuvTables() {
  YuvTables t{};
  for (int y = 0; y < 256; ++y) t.luma[y] = detail::kYuvLuma * (y - 16) + detail::kYuvRound + (kClampBias << 16);
  for (int k = 0; k < kClampEntries; ++k) {
    const int c = k - kClampBias < 0 ? 0 : (k - kClampBias > 255 ? 255 : k - kClampBias);
    t.r[k] = kCellFine.r[c];
    t.g[k] = kCellFine.g[c];
    t.b[k] = kCellFine.b[c];
  }
  return t;
}

constexpr YuvTables kYuv = makeYuvTables();

// The label of one colour from the split index; equals ClassTable::labelRgb() (same cell,
// same in-block index). Table pointers are passed in as locals so that the byte stores of the
// caller, which may alias anything, do not force the compiler to reload them every pixel.
inline std::uint8_t lookupSum(const std::uint16_t* cellBlock, const std::uint8_t* blocks, std::uint32_t s) {
  return blocks[(static_cast<std::size_t>(cellBlock[s & 0x7FFFu]) << 9) | (s >> 16)];
}
inline std::uint8_t lookup(const std::uint16_t* cellBlock, const std::uint8_t* blocks, std::uint32_t r,
                           std::uint32_t g, std::uint32_t b) {
  return lookupSum(cellBlock, blocks, kCellFine.r[r] + kCellFine.g[g] + kCellFine.b[b]);
}
// One YUV pixel: biased luma term c plus the pair's chroma terms (see kYuv).
inline std::uint8_t lookupYuv(const std::uint16_t* cellBlock, const std::uint8_t* blocks, std::int32_t c,
                              std::int32_t cr, std::int32_t cg, std::int32_t cb) {
  return lookupSum(cellBlock, blocks, kYuv.r[(c + cr) >> 16] + kYuv.g[(c + cg) >> 16] + kYuv.b[(c + cb) >> 16]);
}

}  // namespace

void ClassTable::labelImage(const ImageView<const Rgb8>& rgb, const ImageView<std::uint8_t>& labels) const {
  if (rgb.empty() || labels.empty() || rgb.width != labels.width || rgb.height != labels.height) return;
  const int w = rgb.width;
  const std::uint16_t* const cellBlock = cellBlock_;
  const std::uint8_t* const blocks = blocks_.data();
  for (int y = 0; y < rgb.height; ++y) {
    const std::uint8_t* in = reinterpret_cast<const std::uint8_t*>(rgb.row(y));
    std::uint8_t* const out = labels.row(y);
    // Four independent pixels an iteration: three small-table reads and two dependent
    // table reads each, no branch on the colours. Results go out as one 4-byte store.
    int x = 0;
    for (; x + 4 <= w; x += 4, in += 12) {
      std::uint8_t l[4];
      l[0] = lookup(cellBlock, blocks, in[0], in[1], in[2]);
      l[1] = lookup(cellBlock, blocks, in[3], in[4], in[5]);
      l[2] = lookup(cellBlock, blocks, in[6], in[7], in[8]);
      l[3] = lookup(cellBlock, blocks, in[9], in[10], in[11]);
      std::memcpy(out + x, l, 4);
    }
    for (; x < w; ++x, in += 3) out[x] = lookup(cellBlock, blocks, in[0], in[1], in[2]);
  }
}

bool ClassTable::labelYuyvImage(const ImageView<const std::uint8_t>& yuyv,
                                const ImageView<std::uint8_t>& labels) const {
  if (yuyv.empty() || labels.empty() || yuyv.width != labels.width || yuyv.height != labels.height ||
      (yuyv.width & 1) != 0)
    return false;
  const std::uint16_t* const cellBlock = cellBlock_;
  const std::uint8_t* const blocks = blocks_.data();
  for (int y = 0; y < yuyv.height; ++y) {
    const std::uint8_t* in = yuyv.row(y);
    std::uint8_t* const out = labels.row(y);
    // Y0 U Y1 V: two pixels share the chroma pair (YUV 4:2:2), so its three terms are
    // computed once; the clamp is in the tables (kYuv). Same result as labelYuv().
    for (int x = 0; x < yuyv.width; x += 2, in += 4) {
      const std::int32_t du = in[1] - 128, dv = in[3] - 128;
      const std::int32_t cr = detail::kYuvVr * dv, cg = -detail::kYuvUg * du - detail::kYuvVg * dv;
      const std::int32_t cb = detail::kYuvUb * du;
      out[x] = lookupYuv(cellBlock, blocks, kYuv.luma[in[0]], cr, cg, cb);
      out[x + 1] = lookupYuv(cellBlock, blocks, kYuv.luma[in[2]], cr, cg, cb);
    }
  }
  return true;
}

}  // namespace cuboid
