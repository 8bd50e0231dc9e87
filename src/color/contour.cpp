// SPDX-License-Identifier: MIT
// Contour tracing, Douglas-Peucker, monotone-chain hull and rotating calipers (no recursion).
#include "color/contour.h"

#include <cmath>

#include "color/det_math.h"

// CUBOID_CONTOUR_SCALAR forces the scalar twin of the farthest-point scans (to test it on a
// SIMD machine).
#if defined(CUBOID_CONTOUR_SCALAR)
#elif defined(__SSE2__)
#include <emmintrin.h>
#define CUBOID_CONTOUR_SSE2 1
#elif defined(__ARM_NEON)
#include <arm_neon.h>
#define CUBOID_CONTOUR_NEON 1
#endif

namespace cuboid {
namespace {

// Directions clockwise on screen (y down): E, SE, S, SW, W, NW, N, NE.
constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};

// The walk's sweep (traceOuterContourOf, step 2) after arriving in direction d: it starts
// just left of the way it came, d-1 after a straight move and d-2 after a diagonal one, and
// turns clockwise through all eight directions.
struct Sweeps {
  int dir[8][8];
};
constexpr Sweeps makeSweeps() {
  Sweeps s{};
  for (int d = 0; d < 8; ++d) {
    const int start = (d & 1) == 0 ? (d + 7) & 7 : (d + 6) & 7;
    for (int k = 0; k < 8; ++k) s.dir[d][k] = (start + k) & 7;
  }
  return s;
}
constexpr Sweeps kSweep = makeSweeps();

// Twice the signed area of triangle (o, a, b); > 0 when b is left of o->a (math orientation).
inline std::int64_t cross(PointI o, PointI a, PointI b) {
  return static_cast<std::int64_t>(a.x - o.x) * (b.y - o.y) - static_cast<std::int64_t>(a.y - o.y) * (b.x - o.x);
}

// 128-bit products for exact area comparisons (GCC and Clang on x86-64 and aarch64).
__extension__ typedef __int128 Int128;

inline std::int64_t dot(PointI a, std::int64_t ex, std::int64_t ey) { return a.x * ex + a.y * ey; }

// The Douglas-Peucker scans (simplifyClosedContourCount): of points first..last-1 the one
// farthest from the point a, or from the line through a in direction (ex, ey); the first of
// equal ones. The measure is exact in 32 bits: image coordinates lie in 0..32767, so every
// difference fits 16 bits, and a squared distance px^2 + py^2 or a cross product
// |ex * py - ey * px| is below 2 * 32767^2 < 2^31. The line's measure is |cross|, which
// orders the points as cross^2 does. Four points a step with SIMD (SSE2: the differences
// packed to 16 bits and one multiply-add for both terms; NEON: 32-bit multiplies), lane l
// keeping its own first maximum; the lanes' maxima are then merged (the larger, and of
// equal ones the lower index) and the tail is scanned one point at a time.
struct Farthest {
  std::size_t at;
  std::int64_t measure;  ///< -1 for an empty range
};

template <bool Line>
inline std::int64_t measureOf(PointI p, PointI a, std::int32_t ex, std::int32_t ey) {
  const std::int64_t px = p.x - a.x, py = p.y - a.y;
  if (Line) {
    const std::int64_t c = ex * py - ey * px;
    return c < 0 ? -c : c;
  }
  return px * px + py * py;
}

#if defined(CUBOID_CONTOUR_SSE2) || defined(CUBOID_CONTOUR_NEON)
// Lanes' first maxima merged: the largest, and of equal ones the lowest index.
inline Farthest mergeLanes(const std::int32_t best[4], const std::int32_t at[4]) {
  Farthest f{static_cast<std::size_t>(at[0]), best[0]};
  for (int l = 1; l < 4; ++l) {
    if (best[l] > f.measure || (best[l] == f.measure && static_cast<std::size_t>(at[l]) < f.at)) {
      f.measure = best[l];
      f.at = static_cast<std::size_t>(at[l]);
    }
  }
  return f;
}

// The vector steps pay from about two of them on; shorter chains are scanned one by one.
constexpr std::size_t kMinVectorPoints = 8;
#endif

template <bool Line>
Farthest farthest(const PointI* pts, std::size_t first, std::size_t last, PointI a, std::int32_t ex, std::int32_t ey) {
  Farthest f{first, -1};
  std::size_t k = first;
#if defined(CUBOID_CONTOUR_SSE2) || defined(CUBOID_CONTOUR_NEON)
  if (last - first >= kMinVectorPoints) {
    alignas(16) std::int32_t best[4], at[4];
#if defined(CUBOID_CONTOUR_SSE2)
    const __m128i origin = _mm_set_epi32(a.y, a.x, a.y, a.x);
    // (x, y) pairs of 16-bit differences times (-ey, ex) pairs, or times themselves.
    const __m128i weights = _mm_set1_epi32(static_cast<int>((static_cast<std::uint32_t>(ex) << 16) |
                                                            (static_cast<std::uint32_t>(-ey) & 0xFFFFu)));
    __m128i vBest = _mm_set1_epi32(-1), vAt = _mm_setzero_si128();
    __m128i index = _mm_add_epi32(_mm_set1_epi32(static_cast<int>(first)), _mm_set_epi32(3, 2, 1, 0));
    const __m128i four = _mm_set1_epi32(4);
    for (; k + 4 <= last; k += 4) {
      const __m128i p01 = _mm_sub_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(pts + k)), origin);
      const __m128i p23 = _mm_sub_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(pts + k + 2)), origin);
      const __m128i d = _mm_packs_epi32(p01, p23);  // exact: the differences fit 16 bits
      __m128i m;
      if (Line) {
        const __m128i c = _mm_madd_epi16(d, weights);
        const __m128i sign = _mm_srai_epi32(c, 31);
        m = _mm_sub_epi32(_mm_xor_si128(c, sign), sign);
      } else {
        m = _mm_madd_epi16(d, d);
      }
      const __m128i gt = _mm_cmpgt_epi32(m, vBest);
      vBest = _mm_or_si128(_mm_and_si128(gt, m), _mm_andnot_si128(gt, vBest));
      vAt = _mm_or_si128(_mm_and_si128(gt, index), _mm_andnot_si128(gt, vAt));
      index = _mm_add_epi32(index, four);
    }
    _mm_store_si128(reinterpret_cast<__m128i*>(best), vBest);
    _mm_store_si128(reinterpret_cast<__m128i*>(at), vAt);
#else
    const int32x4_t ax = vdupq_n_s32(a.x), ay = vdupq_n_s32(a.y), vEx = vdupq_n_s32(ex), vEy = vdupq_n_s32(ey);
    int32x4_t vBest = vdupq_n_s32(-1), vAt = vdupq_n_s32(0);
    static const std::int32_t kLane[4] = {0, 1, 2, 3};
    int32x4_t index = vaddq_s32(vdupq_n_s32(static_cast<std::int32_t>(first)), vld1q_s32(kLane));
    const int32x4_t four = vdupq_n_s32(4);
    for (; k + 4 <= last; k += 4) {
      const int32x4x2_t xy = vld2q_s32(&pts[k].x);  // x of four points, y of four points
      const int32x4_t px = vsubq_s32(xy.val[0], ax), py = vsubq_s32(xy.val[1], ay);
      const int32x4_t m = Line ? vabsq_s32(vsubq_s32(vmulq_s32(vEx, py), vmulq_s32(vEy, px)))
                               : vaddq_s32(vmulq_s32(px, px), vmulq_s32(py, py));
      const uint32x4_t gt = vcgtq_s32(m, vBest);
      vBest = vbslq_s32(gt, m, vBest);
      vAt = vbslq_s32(gt, index, vAt);
      index = vaddq_s32(index, four);
    }
    vst1q_s32(best, vBest);
    vst1q_s32(at, vAt);
#endif
    f = mergeLanes(best, at);
  }
#endif
  for (; k < last; ++k) {
    const std::int64_t m = measureOf<Line>(pts[k], a, ex, ey);
    if (m > f.measure) {
      f.measure = m;
      f.at = k;
    }
  }
  return f;
}


}  // namespace

void RotatedRect::corners(float xs[4], float ys[4]) const {
  const double c = static_cast<double>(axisX), s = static_cast<double>(axisY);
  const double hl = 0.5 * static_cast<double>(lengthPx), hw = 0.5 * static_cast<double>(widthPx);
  const double sx[4] = {hl, -hl, -hl, hl}, sy[4] = {hw, hw, -hw, -hw};
  for (int i = 0; i < 4; ++i) {
    xs[i] = static_cast<float>(static_cast<double>(cx) + c * sx[i] - s * sy[i]);
    ys[i] = static_cast<float>(static_cast<double>(cy) + s * sx[i] + c * sy[i]);
  }
}

namespace {

// One tracer for both label types (component ids, class labels); see contour.h. Checked
// tests every probe against the image bounds; without it the caller guarantees that the
// region keeps a pixel's distance from every border, so each probe (an 8-neighbour of a
// region pixel) lies inside, and the walk reads through a pointer and fixed offsets. Both
// variants probe the same pixels in the same order.
template <bool Checked, typename T>
ContourTrace traceOuterContourOf(const ImageView<const T>& labels, T id, int startX, int startY, Span<PointI> out) {
  ContourTrace t;
  if (out.empty()) {
    t.truncated = true;
    return t;
  }
  const std::ptrdiff_t stride = static_cast<std::ptrdiff_t>(labels.strideBytes / sizeof(T));
  std::ptrdiff_t off[8];
  for (int k = 0; k < 8; ++k) off[k] = kDx[k] + kDy[k] * stride;
  // p points at pixel (px, py) of the walk below (kept by the unchecked variant only).
  const T* p = labels.row(startY) + startX;
  auto inside = [&](int x, int y, int dir) {
    if (Checked) return labels.contains(x + kDx[dir], y + kDy[dir]) && labels.at(x + kDx[dir], y + kDy[dir]) == id;
    return p[off[dir]] == id;
  };
  out[0] = PointI{startX, startY};
  t.count = 1;
  // Step 1: the first move. The start is the region's first raster pixel, so W, NW, N and NE
  // are background; searching clockwise from NE finds the first boundary neighbour.
  int d0 = -1;
  for (int k = 0; k < 8; ++k) {
    const int dir = (7 + k) & 7;
    if (inside(startX, startY, dir)) {
      d0 = dir;
      break;
    }
  }
  if (d0 < 0) return t;  // an isolated pixel

  // Step 2: walk. Arriving in direction d, the search restarts just left of the way we came
  // (d-1 after a straight move, d-2 after a diagonal one: kSweep), which is known
  // background, and sweeps clockwise; the region therefore stays on the right and only the
  // outer boundary is followed. Stop on returning to the start about to repeat the first move.
  // The unchecked walk reads its sweeps' pixel offsets from a table (kSweep in pixels) and
  // knows the start by its pointer.
  std::ptrdiff_t sweepOff[8][8] = {};
  if (!Checked)
    for (int a = 0; a < 8; ++a)
      for (int k = 0; k < 8; ++k) sweepOff[a][k] = off[kSweep.dir[a][k]];
  const T* const pStart = p;
  int px = startX + kDx[d0], py = startY + kDy[d0], d = d0;
  if (!Checked) p += off[d0];
  for (;;) {
    int nd = -1;
    for (int k = 0; k < 8; ++k) {
      if (Checked ? inside(px, py, kSweep.dir[d][k]) : p[sweepOff[d][k]] == id) {
        nd = kSweep.dir[d][k];
        break;
      }
    }
    // nd >= 0 always: at least the pixel we came from is inside.
    if (nd == d0 && (Checked ? px == startX && py == startY : p == pStart)) break;
    if (static_cast<std::size_t>(t.count) >= out.size()) {
      t.truncated = true;
      break;
    }
    out[static_cast<std::size_t>(t.count++)] = PointI{px, py};
    px += kDx[nd];
    py += kDy[nd];
    if (!Checked) p += off[nd];
    d = nd;
  }
  return t;
}

}  // namespace

ContourTrace traceOuterContour(const ImageView<const std::int32_t>& labels, std::int32_t id, int startX, int startY,
                               Span<PointI> out) {
  return traceOuterContourOf<true>(labels, id, startX, startY, out);
}

ContourTrace traceOuterContour(const ImageView<const std::uint8_t>& classMap, std::uint8_t label, int startX,
                               int startY, Span<PointI> out) {
  return traceOuterContourOf<true>(classMap, label, startX, startY, out);
}

ContourTrace traceOuterContour(const ImageView<const std::uint8_t>& classMap, std::uint8_t label, int startX,
                               int startY, const int bbox[4], Span<PointI> out) {
  const bool interior = bbox[0] >= 1 && bbox[1] >= 1 && bbox[2] <= classMap.width - 2 && bbox[3] <= classMap.height - 2;
  return interior ? traceOuterContourOf<false>(classMap, label, startX, startY, out)
                  : traceOuterContourOf<true>(classMap, label, startX, startY, out);
}

int simplifyClosedContourCount(Span<const PointI> contour, float epsilonPx, Span<std::uint8_t> keep,
                               Span<std::int32_t> stack, int stopAbove) {
  const std::size_t n = contour.size();
  if (n <= 2) return static_cast<int>(n);
  if (keep.size() < n || stack.size() < 4 * n) return static_cast<int>(n);  // no scratch: unsimplified
  // Step 1: split the loop at the point farthest from the first one.
  const PointI* const pts = contour.data();
  const std::size_t far = farthest<false>(pts, 1, n, pts[0], 0, 0).at;
  for (std::size_t i = 0; i < n; ++i) keep[i] = 0;
  keep[0] = 1;
  keep[far] = 1;
  // Every split keeps a point strictly inside its chain, and chains are disjoint, so each
  // kept point is new: the count only grows, and once past stopAbove it stays past it.
  int count = 2;
  // Step 2: explicit stack of (first, last) chains; index n stands for point 0 (the wrap).
  const double eps2 = static_cast<double>(epsilonPx) * static_cast<double>(epsilonPx);
  std::size_t top = 0;
  auto push = [&](std::size_t i, std::size_t j) {
    if (j > i + 1) {
      stack[top++] = static_cast<std::int32_t>(i);
      stack[top++] = static_cast<std::int32_t>(j);
    }
  };
  push(0, far);
  push(far, n);
  while (top > 0) {
    const std::size_t j = static_cast<std::size_t>(stack[--top]);
    const std::size_t i = static_cast<std::size_t>(stack[--top]);
    const PointI a = contour[i], b = contour[j % n];
    const std::int32_t ex = b.x - a.x, ey = b.y - a.y;
    const double len2 = static_cast<double>(static_cast<std::int64_t>(ex) * ex + static_cast<std::int64_t>(ey) * ey);
    double worst = -1;
    std::size_t at = i;
    if (len2 == 0) {
      // a == b (an out-and-back spur): the squared distance to the point a.
      const Farthest f = farthest<false>(pts, i + 1, j, a, 0, 0);
      worst = static_cast<double>(f.measure);
      at = f.at;
    } else {
      // The squared distance to the line a-b is c^2 / len2 with c the cross product; len2 is
      // the chain's constant, so the farthest point is the one with the largest c^2 (the
      // largest |c|), found in exact integers without a division a point. It is the same
      // point as comparing the quotients: c^2 < 2^46 for image coordinates, so distinct c^2
      // stay distinct after the (correctly rounded) division, and ties keep the first point
      // either way.
      const Farthest f = farthest<true>(pts, i + 1, j, a, ex, ey);
      at = f.at;
      worst = static_cast<double>(f.measure * f.measure) / len2;
    }
    if (worst > eps2) {
      keep[at] = 1;
      if (++count > stopAbove) return count;
      push(i, at);
      push(at, j);
    }
  }
  return count;
}

RotatedRect minAreaRectOfRows(int y0, Span<const std::int32_t> rowMin, Span<const std::int32_t> rowMax,
                              Span<PointI> hull) {
  RotatedRect rect;
  const std::size_t rows = rowMin.size();
  if (rows == 0 || rowMax.size() != rows || hull.size() < 4 * (rows + 1) + 1) return rect;
  // Step 1: corner points in doubled coordinates (a pixel edge at x - 0.5 becomes 2x - 1, so
  // everything stays integer and exact). Level k is the horizontal line between rows k-1
  // and k; only its outermost corners can be hull vertices: left(k) and right(k), at the
  // same height, left(k) strictly left of right(k). In (y, x) order they are left(0),
  // right(0), left(1), right(1), ...
  auto levelY = [&](std::size_t k) { return 2 * (y0 + static_cast<std::int32_t>(k)) - 1; };
  auto left = [&](std::size_t k) {
    const std::int32_t lo = k == 0      ? rowMin[0]
                            : k == rows ? rowMin[rows - 1]
                                        : (rowMin[k - 1] < rowMin[k] ? rowMin[k - 1] : rowMin[k]);
    return PointI{2 * lo - 1, levelY(k)};
  };
  auto right = [&](std::size_t k) {
    const std::int32_t hi = k == 0      ? rowMax[0]
                            : k == rows ? rowMax[rows - 1]
                                        : (rowMax[k - 1] > rowMax[k] ? rowMax[k - 1] : rowMax[k]);
    return PointI{2 * hi + 1, levelY(k)};
  };
  // Step 2: Andrew's monotone chain over the points in (y, x) order, collinear points
  // dropped: the forward half runs from left(0) down the right side to right(rows), the
  // backward half from there up the left side to left(0). A point left(k), k > 0, lies
  // strictly left of right(k) at the same height and so is never a vertex of the right
  // side, nor is right(k), k < rows, of the left side; the chain of a set is its convex hull
  // side, which these points cannot change, so each half walks only its own side's points
  // (and the shared ends): the same vertices as walking all of them, for half the work.
  std::size_t h = 0;
  auto add = [&](PointI p, std::size_t base) {
    while (h >= base && cross(hull[h - 2], hull[h - 1], p) <= 0) --h;
    hull[h++] = p;
  };
  // A level between two levels of its own x (a vertical stretch of a side, as along a
  // brick's upright edges) is collinear with them and never a vertex either: it is passed
  // over without a cross product.
  add(left(0), 2);
  for (std::size_t k = 0; k <= rows; ++k) {
    const PointI p = right(k);
    if (k > 0 && k < rows && hull[h - 1].x == p.x && right(k + 1).x == p.x) continue;
    add(p, 2);
  }
  for (std::size_t k = rows + 1, t = h + 1; k-- > 0;) {
    const PointI p = left(k);
    if (k > 0 && k < rows && hull[h - 1].x == p.x && left(k - 1).x == p.x) continue;
    add(p, t);
  }
  --h;  // the first point was appended again at the end
  // The chain runs along the top to the right, down the right side, back along the bottom
  // and up the left side: for every non-empty row set (a hull of positive area) that is
  // counter-clockwise in the math sense of (x, y) (clockwise on screen, y pointing down),
  // interior on the left of each edge, as the calipers below need; no orientation test.

  // Step 3: rotating calipers. For each hull edge e the rectangle has one side on e; the
  // vertices extreme along e (max, min) and farthest from e move forward monotonically as
  // the edge turns, so all edges cost O(h). Areas are compared exactly in 128-bit integers.
  auto next = [&](std::size_t i) { return i + 1 == h ? 0 : i + 1; };
  std::size_t aMax = 0, bFar = 0, cMin = 0;
  {
    const std::int64_t ex = hull[1].x - hull[0].x, ey = hull[1].y - hull[0].y;
    for (std::size_t j = 1; j < h; ++j) {
      if (dot(hull[j], ex, ey) > dot(hull[aMax], ex, ey)) aMax = j;
      if (dot(hull[j], ex, ey) < dot(hull[cMin], ex, ey)) cMin = j;
      if (dot(hull[j], -ey, ex) > dot(hull[bFar], -ey, ex)) bFar = j;
    }
  }
  // A caliper moves on while the next vertex is no lower (up) or no higher along (ux, uy),
  // at most once round; it returns its vertex's measure, so each vertex's dot product is
  // formed once per edge.
  auto advance = [&](std::size_t& at, std::int64_t ux, std::int64_t uy, bool up) {
    std::int64_t cur = dot(hull[at], ux, uy);
    for (std::size_t s = 0; s < h; ++s) {
      const std::int64_t nxt = dot(hull[next(at)], ux, uy);
      if (up ? nxt < cur : nxt > cur) break;
      at = next(at);
      cur = nxt;
    }
    return cur;
  };
  bool have = false;
  Int128 bestNum = 0;
  std::int64_t bestDen = 1;
  std::int64_t bEx = 1, bEy = 0, bMinU = 0, bMaxU = 0, bMinN = 0, bMaxN = 0;
  for (std::size_t i = 0; i < h; ++i) {
    const PointI p = hull[i], q = hull[next(i)];
    const std::int64_t ex = q.x - p.x, ey = q.y - p.y;
    const std::int64_t nx = -ey, ny = ex;
    const std::int64_t maxU = advance(aMax, ex, ey, true);
    const std::int64_t minU = advance(cMin, ex, ey, false);
    const std::int64_t maxN = advance(bFar, nx, ny, true), minN = dot(p, nx, ny);
    // area = (maxU - minU)(maxN - minN) / |e|^4 * |e|^2 ; compare num/den across edges.
    const Int128 num = static_cast<Int128>(maxU - minU) * (maxN - minN);
    const std::int64_t den = ex * ex + ey * ey;
    if (!have || num * bestDen < bestNum * den) {
      have = true;
      bestNum = num;
      bestDen = den;
      bEx = ex;
      bEy = ey;
      bMinU = minU;
      bMaxU = maxU;
      bMinN = minN;
      bMaxN = maxN;
    }
  }
  // Step 4: the rectangle in pixel units (halve the doubled coordinates).
  const double len2 = static_cast<double>(bEx * bEx + bEy * bEy);
  const double len = std::sqrt(len2);
  const double sideU = static_cast<double>(bMaxU - bMinU) / len / 2.0;
  const double sideN = static_cast<double>(bMaxN - bMinN) / len / 2.0;
  const double midU = 0.5 * static_cast<double>(bMaxU + bMinU), midN = 0.5 * static_cast<double>(bMaxN + bMinN);
  const double ex = static_cast<double>(bEx), ey = static_cast<double>(bEy);
  rect.cx = static_cast<float>((ex * midU - ey * midN) / len2 / 2.0);
  rect.cy = static_cast<float>((ey * midU + ex * midN) / len2 / 2.0);
  const bool alongE = sideU >= sideN;
  rect.lengthPx = static_cast<float>(alongE ? sideU : sideN);
  rect.widthPx = static_cast<float>(alongE ? sideN : sideU);
  // Long-side direction, turned into the half plane x > 0 (or +y) so the angle is in
  // (-pi/2, pi/2]; the unit axis comes from sqrt and division only (deterministic).
  double dx = alongE ? ex : -ey, dy = alongE ? ey : ex;
  if (dx < 0 || (dx == 0 && dy < 0)) {
    dx = -dx;
    dy = -dy;
  }
  rect.angleRad = static_cast<float>(detail::atan2Det(dy, dx));
  rect.axisX = static_cast<float>(dx / len);
  rect.axisY = static_cast<float>(dy / len);
  return rect;
}

}  // namespace cuboid
