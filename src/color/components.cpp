// SPDX-License-Identifier: MIT
// ComponentLabeler: word-wise runs, union-find (parent/size interleaved), stats, on-demand map.
#include "color/components.h"

#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "color/det_math.h"

namespace cuboid {

void ComponentStats::centralMoments(double& mu20, double& mu02, double& mu11) const {
  const double n = areaPx;
  const double mx = static_cast<double>(sumX) / n, my = static_cast<double>(sumY) / n;
  mu20 = static_cast<double>(sumXX) / n - mx * mx;
  mu02 = static_cast<double>(sumYY) / n - my * my;
  mu11 = static_cast<double>(sumXY) / n - mx * my;
}

float ComponentStats::orientationRad() const {
  double mu20 = 0, mu02 = 0, mu11 = 0;
  centralMoments(mu20, mu02, mu11);
  constexpr double kHalfPi = 1.57079632679489661923;
  double a = 0.5 * detail::atan2Det(2.0 * mu11, mu20 - mu02);
  if (a <= -kHalfPi) a += 2 * kHalfPi;
  return static_cast<float>(a);
}

Status ComponentLabeler::configure(int width, int height, int maxComponents, int minRunLength) {
  if (width <= 0 || height <= 0)
    return Status::error(Errc::InvalidArgument, "components: image size %dx%d must be positive", width, height);
  if (width > 32767 || height > 32767 || static_cast<long long>(width) * height > (1LL << 27))
    return Status::error(Errc::OutOfRange, "components: image size %dx%d is too large (side <= 32767, <= 2^27 px)",
                         width, height);
  if (maxComponents <= 0)
    return Status::error(Errc::InvalidArgument, "capacities.maxComponents = %d must be positive", maxComponents);
  if (minRunLength < 1 || minRunLength > width)
    return Status::error(Errc::InvalidArgument, "components: minRunLength %d must be in 1..%d", minRunLength, width);
  width_ = width;
  height_ = height;
  maxComponents_ = maxComponents;
  // Runs of at least L pixels: at most ceil(width / L) a row (runs of two labels may touch).
  // One row's worst case (width runs) more, so that a row is extracted before it is checked.
  const std::size_t perRow = static_cast<std::size_t>((width + minRunLength - 1) / minRunLength);
  runCap_ = static_cast<std::int32_t>(perRow * static_cast<std::size_t>(height));
  const std::size_t maxRuns = static_cast<std::size_t>(runCap_) + static_cast<std::size_t>(width);
  runs_.reset(new Run[maxRuns]());
  uf_.reset(new UfNode[maxRuns]());
  runComp_.reset(new std::int32_t[maxRuns]());
  rowStart_.reset(new std::int32_t[static_cast<std::size_t>(height) + 1]());
  columnSums_.reset(new ColumnSums[static_cast<std::size_t>(width) + 1]);
  columnSums_[0] = ColumnSums{0, 0};
  for (std::int64_t x = 0; x < width; ++x)
    columnSums_[x + 1] = ColumnSums{columnSums_[x].x + x, columnSums_[x].xx + x * x};
  stats_.reset(new ComponentStats[static_cast<std::size_t>(maxComponents)]());
  statCount_ = 0;
  mapPainted_ = true;
  map_.allocate(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) map_.at(x, y) = -1;
  paintLo_.reset(new std::int32_t[static_cast<std::size_t>(height)]);
  paintHi_.reset(new std::int32_t[static_cast<std::size_t>(height)]);
  for (int y = 0; y < height; ++y) {
    paintLo_[y] = width;
    paintHi_[y] = -1;
  }
  return Status::ok();
}

std::int32_t ComponentLabeler::find(std::int32_t i) {
  // Path halving: every visited node skips to its grandparent; iterative, no recursion.
  while (uf_[i].parent != i) {
    uf_[i].parent = uf_[uf_[i].parent].parent;
    i = uf_[i].parent;
  }
  return i;
}

void ComponentLabeler::unite(std::int32_t a, std::int32_t b) {
  a = find(a);
  b = find(b);
  if (a == b) return;
  // The smaller index becomes the root: roots then precede their members, so pass 2 can
  // resolve every run in one forward sweep, and the result does not depend on merge order.
  if (b < a) {
    const std::int32_t t = a;
    a = b;
    b = t;
  }
  uf_[b].parent = a;
  uf_[a].size += uf_[b].size;
}

namespace {

// Bytes of `diff` that are non-zero, as 0x80 in that byte (0 elsewhere). Exact: the low seven
// bits of a byte plus 0x7F set its top bit iff they are non-zero, and never carry out of it.
inline std::uint64_t nonZeroBytes(std::uint64_t diff) {
  constexpr std::uint64_t kLow7 = 0x7F7F7F7F7F7F7F7Full;
  return (((diff & kLow7) + kLow7) | diff) & ~kLow7;
}

}  // namespace

std::int32_t ComponentLabeler::extractRuns(const std::uint8_t* row, std::int32_t n, int x0, int x1) {
  // Runs of equal non-zero labels, left to right. A run starts or ends only where a label
  // differs from its left neighbour, so the row is read eight labels at a time and only those
  // boundaries are visited (one step per boundary, none per pixel): a uniform word, which is
  // most of a frame whether background or a brick's inside, costs one compare.
  // Column x0 - 1 counts as 0 (as the column left of the row does), column x1 likewise.
  const int w = x1;
  std::uint8_t cur = 0;  // label of the segment being walked (0 = background)
  int start = x0;        // its first column
  Run* const runs = runs_.get();
  UfNode* const uf = uf_.get();
  auto boundary = [&](int x) {
    if (cur != 0) {
      runs[n] = Run{static_cast<std::uint16_t>(start), static_cast<std::uint16_t>(x - 1), cur};
      uf[n] = UfNode{n, x - start};
      ++n;
    }
    cur = row[x];
    start = x;
  };
  int x = x0;
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#if defined(__SSE2__)
  // With SSE2 (every x86-64 CPU) one compare of 16 labels with the 16 to their left gives the
  // boundaries as the zero bits of a 16-bit mask. The first step is peeled off (a test in the
  // loop cost 5 % more instructions): column x0's neighbour is 0, so there the left labels
  // are the 16 moved one column to the right, 0 shifted in.
  const auto boundariesOf = [&](const __m128i& v, const __m128i& left) {
    for (unsigned m = ~static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, left))) & 0xFFFFu; m != 0; m &= m - 1)
      boundary(x + __builtin_ctz(m));
  };
  if (x + 16 <= w) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x));
    boundariesOf(v, _mm_slli_si128(v, 1));
    x += 16;
  }
  for (; x + 16 <= w; x += 16)
    boundariesOf(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x)),
                 _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x - 1)));
#else
  // Little endian: byte k of the word is column x + k, so (word << 8) | cur holds each
  // column's left neighbour (cur is column x - 1's label, 0 at x0) and the XOR's non-zero
  // bytes are the boundaries, lowest first. Sixteen labels a step while nothing changes (one
  // test for two words), then eight. Past the first step the neighbours are simply the words
  // read one column to the left, which costs two loads instead of the shifts and ors.
  auto boundaries16 = [&](std::uint64_t dLo, std::uint64_t dHi) {
    for (std::uint64_t m = nonZeroBytes(dLo); m != 0; m &= m - 1) boundary(x + (__builtin_ctzll(m) >> 3));
    for (std::uint64_t m = nonZeroBytes(dHi); m != 0; m &= m - 1) boundary(x + 8 + (__builtin_ctzll(m) >> 3));
  };
  if (x + 16 <= w) {
    std::uint64_t lo, hi;
    std::memcpy(&lo, row + x, 8);
    std::memcpy(&hi, row + x + 8, 8);
    const std::uint64_t dLo = lo ^ (lo << 8);                 // column x0's neighbour is 0
    const std::uint64_t dHi = hi ^ ((hi << 8) | (lo >> 56));  // column x + 8's neighbour is lo's last byte
    if ((dLo | dHi) != 0) boundaries16(dLo, dHi);
    x += 16;
  }
  for (; x + 16 <= w; x += 16) {
    std::uint64_t lo, hi, leftLo, leftHi;
    std::memcpy(&lo, row + x, 8);
    std::memcpy(&hi, row + x + 8, 8);
    std::memcpy(&leftLo, row + x - 1, 8);
    std::memcpy(&leftHi, row + x + 7, 8);
    const std::uint64_t dLo = lo ^ leftLo, dHi = hi ^ leftHi;
    if ((dLo | dHi) == 0) continue;
    boundaries16(dLo, dHi);
  }
#endif
  for (; x + 8 <= w; x += 8) {
    std::uint64_t word;
    std::memcpy(&word, row + x, 8);
    const std::uint64_t diff = word ^ ((word << 8) | cur);
    if (diff == 0) continue;
    for (std::uint64_t m = nonZeroBytes(diff); m != 0; m &= m - 1) boundary(x + (__builtin_ctzll(m) >> 3));
  }
#endif
  // The row's tail (and every column on other byte orders): the same rule a label at a time.
  for (; x < w; ++x)
    if (row[x] != cur) boundary(x);
  if (cur != 0) {
    runs[n] = Run{static_cast<std::uint16_t>(start), static_cast<std::uint16_t>(w - 1), cur};
    uf[n] = UfNode{n, w - start};
    ++n;
  }
  return n;
}

ComponentLabeler::Counts ComponentLabeler::label(const ImageView<const std::uint8_t>& classMap, int minAreaPx,
                                                 int rowFirst, int rowLast, const RowSpan* spans) {
  Counts counts;
  statCount_ = 0;
  if (!runs_) return counts;
  if (classMap.empty() || classMap.width != width_ || classMap.height != height_) {
    // No regions: forget the last frame's runs too, so rowRuns() and componentMap() agree
    // with the empty components().
    for (int y = 0; y <= height_; ++y) rowStart_[y] = 0;
    mapPainted_ = false;
    return counts;
  }
  const int w = width_;

  // Pass 1: runs of equal non-zero labels, row by row, each united with the runs of the row
  // above that touch it 8-connectedly (column ranges within one pixel) and share its class.
  std::int32_t n = 0;
  const int first = rowFirst < 0 ? 0 : rowFirst;
  const int last = rowLast < 0 || rowLast >= height_ ? height_ - 1 : rowLast;
  for (int y = 0; y < height_; ++y) {
    rowStart_[y] = n;
    if (y < first || y > last || counts.truncated) continue;  // an empty row: nothing to merge either
    int x0 = 0, x1 = w;
    if (spans != nullptr) {
      x0 = spans[y].x0 > 0 ? spans[y].x0 : 0;
      x1 = spans[y].x1 < w ? spans[y].x1 : w;
    }
    n = x0 < x1 ? extractRuns(classMap.row(y), n, x0, x1) : n;
    if (n > runCap_) {
      // Only with minRunLength > 1 and a map that breaks it: this row and the rest are empty.
      n = rowStart_[y];
      counts.truncated = true;
      continue;
    }
    if (y == first) continue;
    // Merge with the previous row: both run lists are sorted by column. (The tables are read
    // through local pointers: the union-find's stores could otherwise make the compiler
    // reload them for every run.)
    const Run* const runs = runs_.get();
    UfNode* const uf = uf_.get();
    std::int32_t p = rowStart_[y - 1];
    const std::int32_t pEnd = rowStart_[y];
    for (std::int32_t r = rowStart_[y]; r < n; ++r) {
      const Run cur = runs[r];
      const int reach = cur.x1 + 1;
      while (p < pEnd && runs[p].x1 + 1 < cur.x0) ++p;
      bool attached = false;
      for (std::int32_t q = p; q < pEnd && runs[q].x0 <= reach; ++q) {
        if (runs[q].cls != cur.cls) continue;
        if (!attached) {
          // r is still a singleton with the largest index: hang it under q's root directly.
          const std::int32_t root = find(q);
          uf[r].parent = root;
          uf[root].size += uf[r].size;
          attached = true;
        } else {
          unite(q, r);
        }
      }
    }
  }
  rowStart_[height_] = n;

  // Pass 2: one sweep over the runs in index order, which is raster order, so a region's
  // root (its first run) comes before its members. A root is numbered (= raster order of
  // each region's first pixel), its pixel count deciding small/kept before any id is spent
  // on it, and opens its region's statistics at its own row; a member takes its root's id.
  // A run with an id then adds its closed-form sums: those of x and x^2 are differences of
  // the column sums (configure) at its ends. The component map is not painted here: the
  // colour stage reads regions through their runs (rowRuns) and the class map, so the
  // 4-byte-a-pixel map is only written when someone asks for it (componentMap).
  // (Through local pointers and a local count, as in pass 1: the stores into the statistics
  // could otherwise make the compiler reload every table for every run.)
  const ColumnSums* const sums = columnSums_.get();
  const Run* const runs = runs_.get();
  UfNode* const uf = uf_.get();
  std::int32_t* const runComp = runComp_.get();
  const std::int32_t* const rowStart = rowStart_.get();
  ComponentStats* const stats = stats_.get();
  const int maxComponents = maxComponents_;
  int statCount = 0;
  for (int y = 0; y < height_; ++y) {
    const std::int32_t rEnd = rowStart[y + 1];
    for (std::int32_t r = rowStart[y]; r < rEnd; ++r) {
      const std::int32_t parent = uf[r].parent;
      std::int32_t id = -1;
      if (parent != r) {
        // parent < r was already resolved to its root (roots precede members).
        const std::int32_t root = uf[parent].parent;
        uf[r].parent = root;
        id = runComp[root];
      } else {
        ++counts.found;
        if (uf[r].size < minAreaPx) {
          ++counts.small;
        } else if (statCount >= maxComponents) {
          ++counts.dropped;
        } else {
          ComponentStats& s = stats[statCount];
          s = ComponentStats{};
          s.id = statCount;
          s.classId = runs[r].cls - 1;
          s.startX = runs[r].x0;
          s.startY = y;
          s.bbox[0] = w;
          s.bbox[1] = y;
          s.bbox[2] = -1;
          id = statCount++;
        }
      }
      runComp[r] = id;
      if (id < 0) continue;
      const Run run = runs[r];
      ComponentStats& s = stats[id];
      const std::int64_t len = run.x1 - run.x0 + 1, yy = y;
      const std::int64_t sx = sums[run.x1 + 1].x - sums[run.x0].x;
      const std::int64_t sxx = sums[run.x1 + 1].xx - sums[run.x0].xx;
      s.areaPx += static_cast<int>(len);
      ++s.runs;
      s.sumX += sx;
      s.sumY += yy * len;
      s.sumXX += sxx;
      s.sumYY += yy * yy * len;
      s.sumXY += yy * sx;
      if (run.x0 < s.bbox[0]) s.bbox[0] = run.x0;
      if (run.x1 > s.bbox[2]) s.bbox[2] = run.x1;
      s.bbox[3] = y;
    }
  }
  statCount_ = statCount;
  mapPainted_ = false;
  return counts;
}

ImageView<const std::int32_t> ComponentLabeler::componentMap() const {
  if (mapPainted_ || !runs_) return map_.view().asConst();
  // Paint the last label() result. Only the span of each row that holds kept regions now, or
  // held them when the map was last painted, is rewritten: background rows cost nothing (the
  // map is -1 there already).
  const int w = width_;
  for (int y = 0; y < height_; ++y) {
    const std::int32_t rBegin = rowStart_[y], rEnd = rowStart_[y + 1];
    int lo = w, hi = -1;
    for (std::int32_t r = rBegin; r < rEnd; ++r) {
      if (runComp_[r] < 0) continue;
      if (lo == w) lo = runs_[r].x0;
      hi = runs_[r].x1;
    }
    const int a = lo < paintLo_[y] ? lo : paintLo_[y];
    const int b = hi > paintHi_[y] ? hi : paintHi_[y];
    paintLo_[y] = lo;
    paintHi_[y] = hi;
    if (a > b) continue;
    std::int32_t* out = map_.row(y);
    int x = a;
    for (std::int32_t r = rBegin; r < rEnd; ++r) {
      const std::int32_t id = runComp_[r];
      if (id < 0) continue;
      for (; x < runs_[r].x0; ++x) out[x] = -1;
      for (; x <= runs_[r].x1; ++x) out[x] = id;
    }
    for (; x <= b; ++x) out[x] = -1;
  }
  mapPainted_ = true;
  return map_.view().asConst();
}

}  // namespace cuboid
