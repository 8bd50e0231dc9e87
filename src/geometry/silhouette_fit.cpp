// SPDX-License-Identifier: MIT
// Silhouette fit: a box on a plane posed to match a class mask (see silhouette_fit.h).
#include "geometry/silhouette_fit.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

namespace cuboid {
namespace {

// The search: first and finest steps (metres), the yaw's limit, and a bound on the rounds
// (each round tries six neighbours; the bound is never reached by a converging climb, it
// only caps the work on a pathological mask).
constexpr float kFirstStepM = 0.02f;
constexpr float kFinestStepM = 0.005f;
constexpr float kMaxYawChangeRad = 0.35f;
constexpr int kMaxRounds = 64;
// The band around the silhouette that should hold none of the class is twice as wide as
// the search's step in the image (so that a box a step or two off still sees its edge),
// between these (pixels).
constexpr int kMinBandPx = 2;
constexpr int kMaxBandPx = 8;
// A silhouette is read on about kRowsRead of its rows (every rowStep_-th image row, at most
// every kMaxRowStep-th): the score's resolution across rows is then still a fraction of the
// box's height in the image, at a fraction of the cost for a near box.
constexpr int kRowsRead = 48;
constexpr int kMaxRowStep = 8;
// Evaluations a fit() may make: the first, six a round, one per narrower band, the last.
constexpr int kMaxEvaluations = 1 + 6 * kMaxRounds + 8 + 1;

// The eight corners of `box` at `pose`, projected into the colour image (0 when one is not
// in front of the camera or projects far outside).
int projectCorners(const DepthRegistration& reg, const BoxOnPlane& box, const BoxPose& pose, float growM,
                   Point2f out[8]) {
  const float c = std::cos(pose.yawRad), s = std::sin(pose.yawRad);
  const float hl = 0.5f * box.lengthM + growM, hw = 0.5f * box.widthM + growM;
  // Locals: `out` may alias the box's floats as far as the compiler knows.
  const float e1[3] = {box.e1[0], box.e1[1], box.e1[2]}, e2[3] = {box.e2[0], box.e2[1], box.e2[2]};
  float a[4], b[4];
  for (int corner = 0; corner < 4; ++corner) {
    const float su = (corner == 0 || corner == 3) ? -hl : hl, sv = corner < 2 ? -hw : hw;
    a[corner] = pose.a + su * c - sv * s;
    b[corner] = pose.b + su * s + sv * c;
  }
  Point3f p[8];
  for (int level = 0; level < 2; ++level) {
    const float h = (level == 0 ? box.bottomM : box.topM) - box.d;  // point = a e1 + b e2 + (h - d) n
    const float hn[3] = {h * box.n[0], h * box.n[1], h * box.n[2]};
    for (int corner = 0; corner < 4; ++corner) {
      const float ak = a[corner], bk = b[corner];
      p[4 * level + corner] = Point3f{ak * e1[0] + bk * e2[0] + hn[0], ak * e1[1] + bk * e2[1] + hn[1],
                                      ak * e1[2] + bk * e2[2] + hn[2]};
    }
  }
  for (int k = 0; k < 8; ++k)
    if (!(p[k].z > 0.01f)) return 0;
  float u[8], v[8];
  reg.depthPointsToColor(p, 8, u, v);  // depthPointToColor of each, four at a time
  for (int k = 0; k < 8; ++k) {
    if (!(std::fabs(u[k]) < 1e6f && std::fabs(v[k]) < 1e6f)) return 0;  // NaN or far outside
    out[k] = Point2f{u[k], v[k]};
  }
  return 8;
}

// std::ceil and std::floor of a float well inside the int range (image coordinates), without
// the library call they cost on x86-64 before SSE4.1.
int ceilToInt(float x) {
  const int i = static_cast<int>(x);
  return i + (x > static_cast<float>(i) ? 1 : 0);
}
int floorToInt(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i) ? 1 : 0);
}

// The pixel centres of row y inside the convex polygon poly[0, n): first .. last (first >
// last when none), from the leftmost and rightmost crossings of its edges with the row.
void rowSpan(const Point2f* poly, std::size_t n, int y, int* first, int* last) {
  const float fy = static_cast<float>(y);
  float xl = 1e30f, xr = -1e30f;
  for (std::size_t i = 0; i < n; ++i) {
    const Point2f& p = poly[i];
    const Point2f& q = poly[i + 1 == n ? 0 : i + 1];
    if ((p.y < fy && q.y < fy) || (p.y > fy && q.y > fy)) continue;
    if (p.y == q.y) {
      xl = std::min(xl, std::min(p.x, q.x));
      xr = std::max(xr, std::max(p.x, q.x));
      continue;
    }
    const float x = p.x + (fy - p.y) * (q.x - p.x) / (q.y - p.y);
    xl = std::min(xl, x);
    xr = std::max(xr, x);
  }
  *first = 1;
  *last = 0;
  if (xr < xl) return;
  *first = ceilToInt(xl);
  *last = floorToInt(xr);
}

// convexHull (brick_fit.h) of eight points, the same vertices in the same order: the points
// sorted by (x, then y) and Andrew's monotone chain with the same float turn test. (Points
// that compare equal in the sort are equal in both coordinates, so the order among them
// does not matter.) Without the generic sort it costs a fraction.
float turn(const Point2f& o, const Point2f& a, const Point2f& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}
std::size_t hullOf8(Point2f pts[8], Point2f hull[9]) {
  for (int i = 1; i < 8; ++i) {
    const Point2f p = pts[i];
    int k = i;
    for (; k > 0 && (p.x < pts[k - 1].x || (p.x == pts[k - 1].x && p.y < pts[k - 1].y)); --k) pts[k] = pts[k - 1];
    pts[k] = p;
  }
  std::size_t k = 0;
  for (std::size_t i = 0; i < 8; ++i) {
    while (k >= 2 && turn(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  const std::size_t lower = k + 1;
  for (std::size_t i = 7; i-- > 0;) {
    while (k >= lower && turn(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  return k - 1;  // the last point repeats the first
}

}  // namespace

void SilhouetteFit::configure(int colorWidth, int colorHeight) {
  width_ = std::max(0, colorWidth);
  height_ = std::max(0, colorHeight);
  // The window may reach kMaxBandPx beyond every border (see fit()).
  const int pad = kMaxBandPx + kMaxRowStep;
  prefix_.init(static_cast<std::size_t>(width_ + 2 * pad + 1) * static_cast<std::size_t>(height_ + 2 * pad));
  spanFirst_.init(static_cast<std::size_t>(height_ + 2 * pad));
  spanLast_.init(static_cast<std::size_t>(height_ + 2 * pad));
  grownFirst_.init(static_cast<std::size_t>(height_ + 4 * pad));
  grownLast_.init(static_cast<std::size_t>(height_ + 4 * pad));
  crossA_.init(static_cast<std::size_t>(height_ + 2 * pad));
  crossB_.init(static_cast<std::size_t>(height_ + 2 * pad));
  builtLo_.init(static_cast<std::size_t>(height_ + 2 * pad));
  builtHi_.init(static_cast<std::size_t>(height_ + 2 * pad));
  scored_.init(static_cast<std::size_t>(kMaxEvaluations));
}

void SilhouetteFit::extendRow(std::size_t j, int iLo, int iHi) {
  std::int32_t* const row = prefix_.data() + j * stride_;
  int& lo = builtLo_[j];
  int& hi = builtHi_[j];
  if (lo > hi) {
    row[iLo] = 0;
    lo = hi = iLo;
  }
  // Prefix index i follows column x0_ + i - 1: its term is +1 for the class, -1 for none
  // (and for the padding outside the image), 0 for another class.
  const int y = y0_ + static_cast<int>(j);
  // A local: the int stores into the row may alias the member as far as the compiler knows,
  // which would reload it every column.
  const int x0 = x0_;
  const bool inImage = y >= 0 && y < height_;
  const std::uint8_t* const m = inImage ? map_.row(y) : nullptr;
  const int inLo = inImage ? 0 : width_, inHi = inImage ? width_ - 1 : width_ - 1;  // columns of the image
  if (iHi > hi) {
    std::int32_t acc = row[hi];
    int x = x0 + hi;  // the column of prefix index hi + 1
    const int xEnd = x0 + iHi - 1;
    for (; x <= std::min(xEnd, inLo - 1); ++x) row[x - x0 + 1] = --acc;
    for (; x <= std::min(xEnd, inHi); ++x) {
      acc += term_[m[x]];
      row[x - x0 + 1] = acc;
    }
    for (; x <= xEnd; ++x) row[x - x0 + 1] = --acc;
    hi = iHi;
  }
  if (iLo < lo) {
    std::int32_t acc = row[lo];
    int x = x0 + lo - 1;  // the column of prefix index lo
    const int xEnd = x0 + iLo;
    for (; x >= std::max(xEnd, inHi + 1); --x) row[x - x0] = ++acc;
    for (; x >= std::max(xEnd, inLo); --x) {
      acc -= term_[m[x]];
      row[x - x0] = acc;
    }
    for (; x >= xEnd; --x) row[x - x0] = ++acc;
    lo = iLo;
  }
}

void SilhouetteFit::remember(const BoxPose& pose, int band, int score) {
  Scored e{};
  std::memcpy(&e.a, &pose.a, sizeof e.a);
  std::memcpy(&e.b, &pose.b, sizeof e.b);
  std::memcpy(&e.yaw, &pose.yawRad, sizeof e.yaw);
  e.band = band;
  e.score = score;
  scored_.push(e);  // (full only past kMaxEvaluations, which fit() never makes)
}

int SilhouetteFit::scoreOf(const DepthRegistration& reg, const BoxOnPlane& box, const BoxPose& pose, int band) {
  std::uint32_t a = 0, b = 0, yaw = 0;
  std::memcpy(&a, &pose.a, sizeof a);
  std::memcpy(&b, &pose.b, sizeof b);
  std::memcpy(&yaw, &pose.yawRad, sizeof yaw);
  for (std::size_t i = scored_.size(); i-- > 0;) {
    const Scored& e = scored_[i];
    if (e.a == a && e.b == b && e.yaw == yaw && e.band == band) return e.score;
  }
  int inside = 0;
  const int score = evaluate(reg, box, pose, band, &inside);
  remember(pose, band, score);
  return score;
}

std::size_t SilhouetteFit::silhouette(const DepthRegistration& reg, const BoxOnPlane& box, const BoxPose& pose,
                                      Point2f hull[9]) {
  Point2f corners[8];
  if (projectCorners(reg, box, pose, 0.0f, corners) != 8) return 0;
  return convexHull(Span<Point2f>(corners, 8), Span<Point2f>(hull, 9));
}

int SilhouetteFit::evaluate(const DepthRegistration& reg, const BoxOnPlane& box, const BoxPose& pose, int band,
                            int* inside) {
  ++evaluations_;
  Point2f corners[8], hull[9];
  *inside = 0;
  spanRows_ = 0;
  if (projectCorners(reg, box, pose, 0.0f, corners) != 8) return -(1 << 30);
  const std::size_t n = hullOf8(corners, hull);
  if (n < 3) return -(1 << 30);
  // Step 1: the silhouette's pixel span of every row (pixel centres inside the convex hull):
  // from its top vertex, one walker goes round each way down to the bottom vertex, and a
  // row's span lies between the two walkers' crossings.
  std::size_t top = 0, bottom = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (hull[i].y < hull[top].y) top = i;
    if (hull[i].y > hull[bottom].y) bottom = i;
  }
  // Only every rowStep_-th image row is read (rows whose index is a multiple of it).
  const int pad = kMaxBandPx + rowStep_;
  int rowFirst = std::max(y0_ + pad, ceilToInt(hull[top].y));
  rowFirst += (rowStep_ - rowFirst % rowStep_) % rowStep_;  // rowFirst >= 0
  const int rowLast = std::min(y1_ - pad, floorToInt(hull[bottom].y));
  if (rowLast < rowFirst) return -(1 << 30);
  const int rowsAll = (rowLast - rowFirst) / rowStep_ + 1;
  // The two chains from the top vertex to the bottom one (forwards and backwards round the
  // hull), and each walker's crossing of every row read.
  Point2f chain[2][9];
  int chainSize[2] = {0, 0};
  for (int w = 0; w < 2; ++w) {
    std::size_t i = top;
    chain[w][chainSize[w]++] = hull[i];
    while (i != bottom) {
      i = w == 0 ? (i + 1 == n ? 0 : i + 1) : (i == 0 ? n - 1 : i - 1);
      chain[w][chainSize[w]++] = hull[i];
    }
  }
  walkChain(chain[0], chainSize[0], rowFirst, rowsAll, crossA_.data());
  walkChain(chain[1], chainSize[1], rowFirst, rowsAll, crossB_.data());
  int* const first = spanFirst_.data();
  int* const last = spanLast_.data();
  {
    const float* const xa = crossA_.data();
    const float* const xb = crossB_.data();
    const int minFirst = x0_ + kMaxBandPx, maxLast = x1_ - kMaxBandPx;
    for (int r = 0; r < rowsAll; ++r) {
      const float xl = xb[r] < xa[r] ? xb[r] : xa[r];  // std::min(xa, xb)
      const float xr = xa[r] < xb[r] ? xb[r] : xa[r];  // std::max(xa, xb)
      first[r] = std::max(minFirst, ceilToInt(xl));
      last[r] = std::min(maxLast, floorToInt(xr));
    }
  }
  // Step 2: the sums over the silhouette and over its dilation by a square of `band`
  // pixels (a row's span widened by `band` and joined with those of the `band` rows either
  // side): the band between the two should hold none of the class. The window has room
  // for the band on every side (the spans are clamped inside it by kMaxBandPx).
  // Rows without a pixel centre inside (slivers at the top and bottom vertex) are dropped.
  int skip = 0, rows = rowsAll;
  while (rows > 0 && last[skip] < first[skip]) {
    ++skip;
    --rows;
  }
  while (rows > 0 && last[skip + rows - 1] < first[skip + rows - 1]) --rows;
  if (rows == 0) return -(1 << 30);
  rowFirst += skip * rowStep_;
  const int* const lo = first + skip;
  const int* const hi = last + skip;
  // The silhouette is convex, so its left edge moves left down to its leftmost row and
  // then right again (and the right edge the other way): over any run of rows the span
  // reaches farthest at the row of the run nearest the widest one. A row left empty inside
  // (a box seen edge-on) breaks that, and the rows are then searched one by one.
  int leftmost = 0, rightmost = 0;
  bool gaps = false;
  for (int r = 0; r < rows; ++r) {
    if (lo[r] < lo[leftmost]) leftmost = r;
    if (hi[r] > hi[rightmost]) rightmost = r;
    gaps = gaps || hi[r] < lo[r];
  }
  int sum = 0, count = 0, grownSum = 0;
  // Locals: the int stores below (grownFirst, grownLast) may alias the int members as far as
  // the compiler knows, which would reload them every row. extendRow() writes the built
  // ranges and prefix sums through the same storage, read here through these pointers.
  const int x0 = x0_, rowStep = rowStep_;
  const std::size_t stride = stride_;
  const std::int32_t* const prefix = prefix_.data();
  const int* const builtLo = builtLo_.data();
  const int* const builtHi = builtHi_.data();
  const int bandRows = (band + rowStep - 1) / rowStep;  // the band's height in rows read
  int* const grownFirst = grownFirst_.data() + bandRows;  // indexed by r
  int* const grownLast = grownLast_.data() + bandRows;
  const std::size_t j0 = static_cast<std::size_t>(rowFirst - y0_);  // the window row of r = 0
  const auto windowRow = [&](int r) {
    return j0 + static_cast<std::size_t>(static_cast<std::ptrdiff_t>(r) * rowStep);
  };
  if (!gaps) {
    // Every row r in 0 .. rows - 1 has a span, and the dilated span of row r reaches as far
    // as the rows r - bandRows .. r + bandRows (clipped to the silhouette's) nearest the
    // leftmost and rightmost one.
    // One row; `spanned` (known at compile time) says whether r is a row of the silhouette
    // (0 <= r < rows) or of the band above or below it, so the three runs of rows below need
    // no test of it.
    const auto oneRow = [&](int r, auto spannedFlag) {
      constexpr bool spanned = decltype(spannedFlag)::value;
      const std::size_t j = windowRow(r);
      const int gl = lo[std::max(r - bandRows, std::min(r + bandRows, leftmost))] - band;
      const int gr = hi[std::max(r - bandRows, std::min(r + bandRows, rightmost))] + band;
      // The prefix indices this row reads: gl - x0, gr - x0 + 1 and those of its span.
      int iLo = std::min(gl, gr + 1) - x0, iHi = std::max(gl, gr + 1) - x0;
      if (spanned) {
        iLo = std::min(iLo, lo[r] - x0);
        iHi = std::max(iHi, hi[r] - x0 + 1);
      }
      if (iLo < builtLo[j] || iHi > builtHi[j]) extendRow(j, iLo, iHi);
      const std::int32_t* const row = prefix + j * stride - x0;  // row[x + 1] - row[x0]: x0 .. x
      if (spanned) {
        sum += row[hi[r] + 1] - row[lo[r]];
        count += hi[r] - lo[r] + 1;
      }
      grownSum += row[gr + 1] - row[gl];
      grownFirst[r] = gl;
      grownLast[r] = gr;
    };
    for (int r = -bandRows; r < 0; ++r) oneRow(r, std::false_type{});
    for (int r = 0; r < rows; ++r) oneRow(r, std::true_type{});
    for (int r = rows; r < rows + bandRows; ++r) oneRow(r, std::false_type{});
  } else {
    for (int r = -bandRows; r < rows + bandRows; ++r) {
      const std::size_t j = windowRow(r);
      const bool spanned = r >= 0 && r < rows && hi[r] >= lo[r];
      const int k0 = std::max(0, r - bandRows), k1 = std::min(rows - 1, r + bandRows);
      int gl = 1 << 30, gr = -(1 << 30);
      for (int k = k0; k <= k1; ++k) {
        if (hi[k] < lo[k]) continue;
        gl = std::min(gl, lo[k]);
        gr = std::max(gr, hi[k]);
      }
      const bool grownEmpty = gr < gl;
      gl -= band;
      gr += band;
      int iLo = 1 << 30, iHi = -(1 << 30);
      if (!grownEmpty) {
        iLo = gl - x0;
        iHi = gr - x0 + 1;
      }
      if (spanned) {
        iLo = std::min(iLo, lo[r] - x0);
        iHi = std::max(iHi, hi[r] - x0 + 1);
      }
      if (iLo <= iHi && (iLo < builtLo[j] || iHi > builtHi[j])) extendRow(j, iLo, iHi);
      const std::int32_t* const row = prefix + j * stride - x0;
      if (spanned) {
        sum += row[hi[r] + 1] - row[lo[r]];
        count += hi[r] - lo[r] + 1;
      }
      if (grownEmpty) {
        grownFirst[r] = 1;
        grownLast[r] = 0;
        continue;
      }
      grownSum += row[gr + 1] - row[gl];
      grownFirst[r] = gl;
      grownLast[r] = gr;
    }
  }
  spanRowFirst_ = rowFirst;
  spanSkip_ = skip;
  spanRows_ = rows;
  bandRows_ = bandRows;
  *inside = count;
  // (class - background) inside, plus (background - class) in the band.
  return 2 * sum - grownSum;
}

void SilhouetteFit::walkChain(const Point2f* chain, int size, int rowFirst, int rows, float* out) const {
  // A walker on edge i (chain[i] to chain[i + 1]) moves on while the edge ends above the
  // row (chain[i + 1].y < y); its crossing with the row is then on that edge, or the
  // bottom vertex's x once it got there. The rows an edge serves are those down to its
  // end (y <= chain[i + 1].y, that is y <= floor(chain[i + 1].y) for integer y), and its
  // crossings run as one loop over them.
  int i = 0, r = 0;
  while (r < rows) {
    const int y = rowFirst + r * rowStep_;
    const float fy = static_cast<float>(y);
    while (i != size - 1 && chain[i + 1].y < fy) ++i;
    if (i == size - 1) {
      for (; r < rows; ++r) out[r] = chain[size - 1].x;
      return;
    }
    const Point2f p = chain[i], q = chain[i + 1];
    const int rEnd = std::min(rows - 1, r + (floorToInt(q.y) - y) / rowStep_);
    const float dy = q.y - p.y;
    if (dy > 0 || dy < 0) {
      const float dx = q.x - p.x;
      for (int k = r; k <= rEnd; ++k) out[k] = p.x + (static_cast<float>(rowFirst + k * rowStep_) - p.y) * dx / dy;
    } else {
      for (int k = r; k <= rEnd; ++k) out[k] = q.x;
    }
    r = rEnd + 1;
  }
}

SilhouetteScore SilhouetteFit::countSpans(const ImageView<const std::uint8_t>& map, std::uint8_t label) const {
  // Integer counts, so whole runs of pixels are counted at once.
  SilhouetteScore c;
  const auto matchedIn = [label](const std::uint8_t* m, int x0, int x1) {
    int n = 0;
    for (int x = x0; x <= x1; ++x) n += m[x] == label ? 1 : 0;
    return n;
  };
  for (int r = 0; r < spanRows_; ++r) {
    const std::uint8_t* m = map.row(spanRowFirst_ + r * rowStep_);
    const auto k = static_cast<std::size_t>(spanSkip_ + r);
    const int x0 = spanFirst_[k], x1 = spanLast_[k];
    if (x1 < x0) continue;
    c.inside += x1 - x0 + 1;
    int matched = 0, hidden = 0;
    for (int x = x0; x <= x1; ++x) {
      matched += m[x] == label ? 1 : 0;
      hidden += m[x] != label && m[x] != 0 ? 1 : 0;
    }
    c.matched += matched;
    c.hidden += hidden;
  }
  // The band: the dilation's pixels in the image outside the silhouette's span.
  for (int r = -bandRows_; r < spanRows_ + bandRows_; ++r) {
    const int y = spanRowFirst_ + r * rowStep_;
    if (y < 0 || y >= height_) continue;
    const std::uint8_t* m = map.row(y);
    const auto g = static_cast<std::size_t>(r + bandRows_);
    const bool inRows = r >= 0 && r < spanRows_;
    const int lo = inRows ? spanFirst_[static_cast<std::size_t>(spanSkip_ + r)] : 1;
    const int hi = inRows ? spanLast_[static_cast<std::size_t>(spanSkip_ + r)] : 0;
    const int x0 = std::max(0, grownFirst_[g]), x1 = std::min(width_ - 1, grownLast_[g]);
    // x0 .. x1 without lo .. hi (when that holds a pixel): the run left of it and the one right.
    const int leftEnd = lo <= hi ? std::min(x1, lo - 1) : x1;
    const int rightStart = lo <= hi ? std::max(x0, hi + 1) : x1 + 1;
    if (leftEnd >= x0) {
      c.band += leftEnd - x0 + 1;
      c.bandMatched += matchedIn(m, x0, leftEnd);
    }
    if (x1 >= rightStart) {
      c.band += x1 - rightStart + 1;
      c.bandMatched += matchedIn(m, rightStart, x1);
    }
  }
  return c;
}

bool SilhouetteFit::fit(const DepthRegistration& reg, const ImageView<const std::uint8_t>& map, std::uint8_t label,
                        const BoxOnPlane& box, float maxShiftM, BoxPose* pose, SilhouetteScore* score) {
  *score = SilhouetteScore{};
  if (map.empty() || map.width != width_ || map.height != height_ || !(maxShiftM > 0) || !(box.lengthM > 0)) return false;
  // The window: every pixel any pose of the search can cover. Each corner stays within
  // maxShiftM plus the yaw's limit times the half diagonal of where it started, so the
  // footprint grown by that much on every side holds them all.
  // The yaw may move the box's ends by maxShiftM as well (and at most kMaxYawChangeRad).
  const float maxYaw = std::min(kMaxYawChangeRad, 2.0f * maxShiftM / box.lengthM);
  const float halfDiag = 0.5f * std::sqrt(box.lengthM * box.lengthM + box.widthM * box.widthM);
  Point2f grown[8];
  if (projectCorners(reg, box, *pose, maxShiftM + maxYaw * halfDiag, grown) != 8) return false;
  float uLo = grown[0].x, uHi = grown[0].x, vLo = grown[0].y, vHi = grown[0].y;
  for (const Point2f& p : grown) {
    uLo = std::min(uLo, p.x);
    uHi = std::max(uHi, p.x);
    vLo = std::min(vLo, p.y);
    vHi = std::max(vHi, p.y);
  }
  // The rows read: about kRowsRead of the starting silhouette's.
  {
    Point2f hull[9];
    const std::size_t n = silhouette(reg, box, *pose, hull);
    if (n < 3) return false;
    float top = hull[0].y, bottom = hull[0].y;
    for (std::size_t i = 1; i < n; ++i) {
      top = std::min(top, hull[i].y);
      bottom = std::max(bottom, hull[i].y);
    }
    rowStep_ = std::max(1, std::min(kMaxRowStep, ceilToInt((bottom - top) / static_cast<float>(kRowsRead))));
  }
  // Outside the image the window is padded with pixels of no class, so that the band of a
  // silhouette at the border is read like any other (the spans stay kMaxBandPx inside it
  // across, and kMaxBandPx plus a row step along).
  const int pad = kMaxBandPx + rowStep_;
  x0_ = std::max(-kMaxBandPx, floorToInt(uLo) - kMaxBandPx);
  y0_ = std::max(-pad, floorToInt(vLo) - pad);
  x1_ = std::min(width_ - 1 + kMaxBandPx, ceilToInt(uHi) + kMaxBandPx);
  y1_ = std::min(height_ - 1 + pad, ceilToInt(vHi) + pad);
  if (x1_ < x0_ || y1_ < y0_) return false;
  // The prefix sums (built by evaluate() where it reads them): columns x0_ .. x1_, a pixel's
  // term by table (+1 the class, -1 none, 0 another class).
  stride_ = static_cast<std::size_t>(x1_ - x0_ + 2);
  map_ = map;
  for (int v = 0; v < 256; ++v) term_[v] = v == label ? 1 : (v == 0 ? -1 : 0);
  for (int j = 0; j <= y1_ - y0_; ++j) {
    builtLo_[static_cast<std::size_t>(j)] = 1;
    builtHi_[static_cast<std::size_t>(j)] = 0;
  }
  scored_.clear();

  const BoxPose start = *pose;
  // Pixels a metre at the box (its centre's depth; the two cameras' depths differ by mm).
  const float h = 0.5f * (box.bottomM + box.topM) - box.d;
  const float zc = start.a * box.e1[2] + start.b * box.e2[2] + h * box.n[2];
  const float pxPerM = static_cast<float>(reg.calibration().color.fx) / std::max(0.1f, zc);
  const auto bandFor = [pxPerM](float step) {
    return std::max(kMinBandPx, std::min(kMaxBandPx, static_cast<int>(2.0f * step * pxPerM + 0.5f)));
  };
  float step = kFirstStepM;
  int band = bandFor(step);
  BoxPose best = start;
  int inside = 0;
  int bestScore = evaluate(reg, box, best, band, &inside);
  if (inside == 0) return false;
  remember(best, band, bestScore);
  // Whether the spans of the last evaluate() are those of `best` at `band` (evaluate() is a
  // function of the pose and band within a fit), so that countSpans() needs no new one.
  bool spansOfBest = true;
  const float yawPerM = 1.0f / std::max(0.05f, 0.5f * box.lengthM);
  const float ax = std::cos(start.yawRad), ay = std::sin(start.yawRad);
  // Each round tries the six moves, the last successful one first, and takes the first
  // that scores strictly better (a climb mostly keeps its direction, so a round then costs
  // one evaluation); a round without one halves the step (and the band with it).
  int lastMove = 0;
  for (int round = 0; round < kMaxRounds && step >= kFinestStepM; ++round) {
    bool moved = false;
    for (int t = 0; t < 6 && !moved; ++t) {
      const int move = (lastMove + t) % 6;
      BoxPose c = best;
      const float sign = (move & 1) != 0 ? -1.0f : 1.0f;
      // Along the box's own axes: a move along its length leaves its long edges on their
      // lines, one across it its ends, so the two do not trade against each other.
      if (move < 2) {
        c.a += sign * step * ax;
        c.b += sign * step * ay;
      } else if (move < 4) {
        c.a -= sign * step * ay;
        c.b += sign * step * ax;
      } else {
        c.yawRad += sign * step * yawPerM;
      }
      const float da = c.a - start.a, db = c.b - start.b;
      if (da * da + db * db > maxShiftM * maxShiftM || std::fabs(c.yawRad - start.yawRad) > maxYaw) continue;
      const unsigned evaluationsBefore = evaluations_;
      const int sc = scoreOf(reg, box, c, band);
      const bool evaluated = evaluations_ != evaluationsBefore;  // not a pose scored before
      if (evaluated) spansOfBest = false;
      if (sc > bestScore) {
        bestScore = sc;
        best = c;
        lastMove = move;
        moved = true;
        spansOfBest = evaluated;
      }
    }
    if (moved) continue;
    step *= 0.5f;
    const int narrower = bandFor(step);
    if (narrower != band) {
      band = narrower;
      bestScore = evaluate(reg, box, best, band, &inside);
      remember(best, band, bestScore);
      spansOfBest = true;
    }
  }
  *pose = best;
  if (!spansOfBest) evaluate(reg, box, best, band, &inside);
  *score = countSpans(map, label);
  return true;
}

namespace {
// A convex polygon dilated by a square of half-side d: the hull of its vertices moved by
// +-d in x and y (up to 9 vertices in, 37 out).
std::size_t dilateHull(const Point2f* hull, std::size_t n, float d, Point2f grown[37]) {
  Point2f moved[36];
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 4; ++k)
      moved[4 * i + static_cast<std::size_t>(k)] =
          Point2f{hull[i].x + ((k & 1) != 0 ? d : -d), hull[i].y + ((k & 2) != 0 ? d : -d)};
  return convexHull(Span<Point2f>(moved, 4 * n), Span<Point2f>(grown, 4 * n + 1));
}

// The image rows [*y0, *y1] that a polygon's pixel centres may lie on (empty: y1 < y0).
void rowRange(const Point2f* poly, std::size_t n, int height, int* y0, int* y1) {
  float vLo = poly[0].y, vHi = poly[0].y;
  for (std::size_t i = 1; i < n; ++i) {
    vLo = std::min(vLo, poly[i].y);
    vHi = std::max(vHi, poly[i].y);
  }
  *y0 = std::max(0, ceilToInt(vLo));
  *y1 = std::min(height - 1, floorToInt(vHi));
}
}  // namespace

TopCover SilhouetteFit::topCover(const DepthRegistration& reg, const ImageView<const std::uint8_t>& map,
                                 std::uint8_t label, const BoxOnPlane& box, const BoxPose& pose) {
  TopCover out;
  Point2f corners[8];
  if (map.empty() || projectCorners(reg, box, pose, 0.0f, corners) != 8) return out;
  const Point2f* top = corners + 4;  // the top rectangle's corners, in order round it
  int y0 = 0, y1 = -1;
  rowRange(top, 4, map.height, &y0, &y1);
  if (y1 < y0) return out;
  float uLo = top[0].x, uHi = top[0].x;
  for (int i = 1; i < 4; ++i) {
    uLo = std::min(uLo, top[i].x);
    uHi = std::max(uHi, top[i].x);
  }
  // A grid of at most about 48 rows and 64 columns: the shares are what is used.
  const int rowStep = std::max(1, (y1 - y0 + 1) / 48);
  const int colStep = std::max(1, ceilToInt(uHi - uLo + 1) / 64);
  for (int y = y0; y <= y1; y += rowStep) {
    int first = 0, last = -1;
    rowSpan(top, 4, y, &first, &last);
    const std::uint8_t* m = map.row(y);
    for (int x = std::max(0, first); x <= std::min(map.width - 1, last); x += colStep) {
      ++out.pixels;
      if (m[x] == label)
        ++out.matched;
      else if (m[x] != 0)
        ++out.other;
    }
  }
  return out;
}


GrownSilhouette SilhouetteFit::grownSilhouette(const DepthRegistration& reg, const BoxOnPlane& box,
                                               const BoxPose& pose, int bandPx) {
  GrownSilhouette g;
  g.bandPx = bandPx;
  g.n = silhouette(reg, box, pose, g.hull);
  if (g.n >= 3) g.grownN = dilateHull(g.hull, g.n, static_cast<float>(bandPx), g.grown);
  return g;
}

PairBand SilhouetteFit::bandUnexplained(const ImageView<const std::uint8_t>& map, std::uint8_t label,
                                        const GrownSilhouette* silhouettes, std::size_t count, std::size_t self,
                                        int innerPx) {
  PairBand out;
  const GrownSilhouette& s = silhouettes[self];
  if (s.n < 3 || s.grownN < 3 || map.empty() || count > kMaxExplaining + 1) return out;
  // The others' grown silhouettes: a brick touching this one covers the band along their
  // common side.
  const GrownSilhouette* other[kMaxExplaining];
  std::size_t others = 0;
  for (std::size_t i = 0; i < count; ++i)
    if (i != self && silhouettes[i].n >= 3 && silhouettes[i].grownN >= 3) other[others++] = &silhouettes[i];
  // The ring: inside the silhouette grown by innerPx + bandPx, outside it grown by innerPx
  // (the silhouette and its grown hull themselves for the band at the edge).
  Point2f inHull[37], outHull[37];
  const Point2f* in = s.hull;
  const Point2f* outer = s.grown;
  std::size_t inN = s.n, outN = s.grownN;
  if (innerPx > 0) {
    inN = dilateHull(s.hull, s.n, static_cast<float>(innerPx), inHull);
    outN = dilateHull(s.hull, s.n, static_cast<float>(innerPx + s.bandPx), outHull);
    in = inHull;
    outer = outHull;
    if (inN < 3 || outN < 3) return out;
  }
  int y0 = 0, y1 = -1;
  rowRange(outer, outN, map.height, &y0, &y1);
  for (int y = y0; y <= y1; ++y) {
    int g0 = 0, g1 = -1, h0 = 0, h1 = -1;
    rowSpan(outer, outN, y, &g0, &g1);
    rowSpan(in, inN, y, &h0, &h1);
    const std::uint8_t* m = map.row(y);
    // The ring's row is up to two runs: left of the inner span and right of it. In each, the
    // class pixels are counted at once, and those the others cover are taken off (their
    // spans on the row merged first, so an overlap is not taken off twice).
    int cover0[kMaxExplaining], cover1[kMaxExplaining];
    std::size_t covers = 0;
    for (std::size_t k = 0; k < others; ++k) {
      int o0 = 0, o1 = -1;
      rowSpan(other[k]->grown, other[k]->grownN, y, &o0, &o1);
      if (o1 < o0) continue;
      std::size_t at = covers;  // insertion sort by start
      while (at > 0 && cover0[at - 1] > o0) {
        cover0[at] = cover0[at - 1];
        cover1[at] = cover1[at - 1];
        --at;
      }
      cover0[at] = o0;
      cover1[at] = o1;
      ++covers;
    }
    std::size_t merged = 0;
    for (std::size_t k = 0; k < covers; ++k) {
      if (merged > 0 && cover0[k] <= cover1[merged - 1] + 1) {
        cover1[merged - 1] = std::max(cover1[merged - 1], cover1[k]);
      } else {
        cover0[merged] = cover0[k];
        cover1[merged] = cover1[k];
        ++merged;
      }
    }
    auto classIn = [&](int x0, int x1) {
      int c = 0;
      for (int x = x0; x <= x1; ++x) c += m[x] == label ? 1 : 0;
      return c;
    };
    auto run = [&](int x0, int x1) {
      x0 = std::max(0, x0);
      x1 = std::min(map.width - 1, x1);
      if (x1 < x0) return;
      out.band += x1 - x0 + 1;
      int c = classIn(x0, x1);
      for (std::size_t k = 0; k < merged; ++k) {
        const int a = std::max(x0, cover0[k]), b = std::min(x1, cover1[k]);
        if (a <= b) c -= classIn(a, b);
      }
      out.unexplained += c;
    };
    if (h1 < h0) {
      run(g0, g1);
    } else {
      run(g0, std::min(g1, h0 - 1));
      run(std::max(g0, h1 + 1), g1);
    }
  }
  return out;
}

PairBand SilhouetteFit::pairBand(const DepthRegistration& reg, const ImageView<const std::uint8_t>& map,
                                 std::uint8_t label, const BoxOnPlane& box, const BoxPose& a, const BoxPose& b,
                                 int bandPx) {
  PairBand out;
  Point2f hull[2][9];
  std::size_t n[2] = {silhouette(reg, box, a, hull[0]), silhouette(reg, box, b, hull[1])};
  if (n[0] < 3 || n[1] < 3 || map.empty()) return out;
  const float d = static_cast<float>(bandPx);
  for (int s = 0; s < 2; ++s) {
    // The silhouette dilated by a square of bandPx.
    Point2f grown[37];
    const std::size_t gn = dilateHull(hull[s], n[s], d, grown);
    if (gn < 3) continue;
    int y0 = 0, y1 = -1;
    rowRange(grown, gn, map.height, &y0, &y1);
    for (int y = y0; y <= y1; ++y) {
      // Each polygon's pixel span on this row (first > last: none).
      int g0 = 0, g1 = -1, h0 = 0, h1 = -1, o0 = 0, o1 = -1;
      rowSpan(grown, gn, y, &g0, &g1);
      rowSpan(hull[s], n[s], y, &h0, &h1);
      rowSpan(hull[1 - s], n[1 - s], y, &o0, &o1);
      const std::uint8_t* m = map.row(y);
      for (int x = std::max(0, g0); x <= std::min(map.width - 1, g1); ++x) {
        if (x >= h0 && x <= h1) continue;
        ++out.band;
        if (m[x] == label && !(x >= o0 && x <= o1)) ++out.unexplained;
      }
    }
  }
  return out;
}

}  // namespace cuboid
