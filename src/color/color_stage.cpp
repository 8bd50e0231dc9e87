// SPDX-License-Identifier: MIT
// ColorStage: the colour half of the detector, one fixed-memory pass per frame.
#include "color/color_stage.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>

namespace cuboid {

Status ColorStage::configure(const Config& config, int width, int height) {
  if (width <= 0 || height <= 0)
    return Status::error(Errc::InvalidArgument, "color: image size %dx%d must be positive", width, height);
  const ColorParams& p = config.color;
  if (p.minAreaPx < 1) return Status::error(Errc::OutOfRange, "color.minAreaPx = %d must be >= 1", p.minAreaPx);
  if (!(p.polygonEpsilonPx > 0))
    return Status::error(Errc::OutOfRange, "color.polygonEpsilonPx = %g must be > 0",
                         static_cast<double>(p.polygonEpsilonPx));
  if (p.maxPolygonVertices < 3)
    return Status::error(Errc::OutOfRange, "color.maxPolygonVertices = %d must be >= 3", p.maxPolygonVertices);
  if (!(p.voteMaxOverlap >= 0 && p.voteMaxOverlap <= 1))
    return Status::error(Errc::OutOfRange, "color.voteMaxOverlap = %g must be in [0, 1]",
                         static_cast<double>(p.voteMaxOverlap));
  if (!(p.roiEnlarge >= 0 && p.roiEnlarge <= 4) || p.roiMarginPx < 0)
    return Status::error(Errc::OutOfRange, "color.roiEnlarge must be in [0, 4] and color.roiMarginPx >= 0");
  const Capacities& cap = config.capacities;
  if (cap.maxContourPoints < 8)
    return Status::error(Errc::OutOfRange, "capacities.maxContourPoints = %d must be >= 8", cap.maxContourPoints);
  if (cap.maxCandidates < 1)
    return Status::error(Errc::OutOfRange, "capacities.maxCandidates = %d must be >= 1", cap.maxCandidates);
  CUBOID_TRY(table_.configure(config.classes));
  CUBOID_TRY(labeler_.configure(width, height, cap.maxComponents));
  // Every pixel step 3e keeps lies in a 3x3 square it keeps whole, so its runs are 3 long at
  // least: a third of the run table.
  CUBOID_TRY(openedLabeler_.configure(width, height, cap.maxComponents, std::min(3, width)));
  params_ = p;
  width_ = width;
  height_ = height;
  classMap_.allocate(width, height);
  rowSpans_.init(static_cast<std::size_t>(height));
  openedSpans_.init(static_cast<std::size_t>(height));
  eroded_.allocate(width, height);
  spread_.allocate(width, height);
  member_.allocate(width, height);
  opened_.allocate(width, height);
  textured_.init(static_cast<std::size_t>(cap.maxCandidates));
  const std::size_t contourCap = static_cast<std::size_t>(cap.maxContourPoints);
  contour_.init(contourCap);
  keep_.init(contourCap);
  stack_.init(4 * contourCap);
  rowMin_.init(static_cast<std::size_t>(height));
  rowMax_.init(static_cast<std::size_t>(height));
  hull_.init(4 * (static_cast<std::size_t>(height) + 1) + 1);
  filtered_.init(static_cast<std::size_t>(cap.maxComponents));
  order_.init(static_cast<std::size_t>(cap.maxComponents));
  kept_.init(static_cast<std::size_t>(cap.maxCandidates));
  voters_.init(static_cast<std::size_t>(cap.maxCandidates));
  active_.init(static_cast<std::size_t>(cap.maxCandidates));
  rowCover_.init(static_cast<std::size_t>(width));
  return Status::ok();
}

bool ColorStage::describe(const ComponentStats& c, const ImageView<const std::uint8_t>& map, Candidate& out,
                          FrameStats& stats, bool* textured) {
  if (textured != nullptr) *textured = false;
  // Step 3a: the outer contour. A contour longer than the capacity cannot be a brick's
  // outline at any sensible capacity (a convex blob's 8-connected contour is shorter than
  // 2 (w + h)); it is counted and the region dropped rather than judged on a fragment.
  // Traced on the 8-bit class map, which is equivalent for a connected component (contour.h)
  // and lets the labeller skip painting its 32-bit component map.
  const ContourTrace trace = traceOuterContour(map, static_cast<std::uint8_t>(c.classId + 1),
                                               c.startX, c.startY, c.bbox, Span<PointI>(contour_.data(), contour_.capacity()));
  if (trace.truncated) {
    stats.add(Counter::TruncatedContours);
    return false;
  }
  const Span<const PointI> contour(contour_.data(), static_cast<std::size_t>(trace.count));
  // Step 3b: Douglas-Peucker; a ragged outline needs many lines: texture, not a brick.
  const int vertices = simplifyClosedContourCount(contour, params_.polygonEpsilonPx,
                                                  Span<std::uint8_t>(keep_.data(), keep_.capacity()),
                                                  Span<std::int32_t>(stack_.data(), stack_.capacity()),
                                                  params_.maxPolygonVertices);
  // Step 3b': specks of the class on the ground (sand of a brick's colour) that touch a
  // region fray its outline too: a region that fills most of its minimum-area rectangle
  // (step 3c) is kept however many vertices its polygon has; texture (grass, speckle
  // clusters) fills far less.
  const bool ragged = vertices > params_.maxPolygonVertices;
  // Step 3c: per-row extents from the contour (every row's outermost pixels touch the
  // outer background, so the outer contour visits them), then hull + calipers.
  const int y0 = c.bbox[1], rows = c.bbox[3] - c.bbox[1] + 1;
  for (int i = 0; i < rows; ++i) {
    rowMin_[static_cast<std::size_t>(i)] = INT_MAX;
    rowMax_[static_cast<std::size_t>(i)] = INT_MIN;
  }
  for (const PointI& q : contour) {
    const std::size_t r = static_cast<std::size_t>(q.y - y0);
    if (q.x < rowMin_[r]) rowMin_[r] = q.x;
    if (q.x > rowMax_[r]) rowMax_[r] = q.x;
  }
  const std::size_t rowCount = static_cast<std::size_t>(rows);
  out = Candidate{};
  out.classId = c.classId;
  out.componentId = c.id;
  out.areaPx = c.areaPx;
  for (int k = 0; k < 4; ++k) out.bbox[k] = c.bbox[k];
  out.centroid[0] = c.centroidX();
  out.centroid[1] = c.centroidY();
  out.rect = minAreaRectOfRows(y0, Span<const std::int32_t>(rowMin_.data(), rowCount),
                               Span<const std::int32_t>(rowMax_.data(), rowCount),
                               Span<PointI>(hull_.data(), hull_.capacity()));
  if (ragged && !(static_cast<float>(c.areaPx) >= params_.raggedMinFill * out.rect.lengthPx * out.rect.widthPx)) {
    if (textured != nullptr) {
      stats.add(Counter::TexturedRegions);
      *textured = true;
    }
    return false;
  }
  out.momentAngleRad = c.orientationRad();
  out.polygonVertices = vertices;  // over maxPolygonVertices: "more" (the count stops early)
  // Step 3d: the enlarged box handed to the depth stage.
  const int w = c.bbox[2] - c.bbox[0] + 1, h = c.bbox[3] - c.bbox[1] + 1;
  const int gx = std::max(params_.roiMarginPx, static_cast<int>(std::ceil(params_.roiEnlarge * static_cast<float>(w))));
  const int gy = std::max(params_.roiMarginPx, static_cast<int>(std::ceil(params_.roiEnlarge * static_cast<float>(h))));
  out.roi[0] = std::max(0, c.bbox[0] - gx);
  out.roi[1] = std::max(0, c.bbox[1] - gy);
  out.roi[2] = std::min(width_ - 1, c.bbox[2] + gx);
  out.roi[3] = std::min(height_ - 1, c.bbox[3] + gy);
  return true;
}

namespace {
// Step 3e: a region found in a textured one must fill this share of its minimum-area
// rectangle. A brick's image (its top and the sides in view, a convex hexagon) fills more
// than three quarters of it; what opening leaves of real textures (carpet, wood, cloth in
// ../shared/realdata) fills 0.36-0.85, the large pieces of it under 0.72.
constexpr float kOpenedMinFill = 0.72f;
}  // namespace

void ColorStage::openTextured(FrameStats& stats) {
  // Step 3e: a textured region is dropped (step 3b) because its outline is ragged. Ground
  // of nearly a class's colour (sand under a warm white balance, grass under a cool one)
  // gives that class's label to scattered pixels, and a brick lying there merges with
  // them. The brick is solid and the specks are not: within the region's box, a pixel of
  // the region stays if some 3x3 square of the region holds it (an opening: erosion, then
  // dilation within the region). Isolated specks and lines one or two pixels thin vanish,
  // a brick loses nothing but such fringes. The regions left are labelled apart from the
  // first pass and described as in step 3, and must fill kOpenedMinFill of their rectangle
  // (grass blades vanish; what is left of other textures is mostly a loose blob).
  // Both are separable, 3 in a row then 3 in a column, in byte loops the compiler turns
  // into vector code: spread_ holds the row step, eroded_ the erosion.
  int rowFirst = height_, rowLast = -1;  // the rows the boxes span, all that opened_ may hold
  // ... and in each of them the columns from the first box's left edge to the last's right.
  RowSpan* const spans = openedSpans_.data();
  for (const Textured& t : textured_)
    for (int y = t.bbox[1]; y <= t.bbox[3]; ++y) spans[y] = RowSpan{width_, 0};
  for (const Textured& t : textured_) {
    for (int y = t.bbox[1]; y <= t.bbox[3]; ++y) {
      spans[y].x0 = std::min(spans[y].x0, t.bbox[0]);
      spans[y].x1 = std::max(spans[y].x1, t.bbox[2] + 1);
    }
  }
  for (const Textured& t : textured_) {
    const auto label = static_cast<std::uint8_t>(t.classId + 1);
    const int x0 = t.bbox[0], y0 = t.bbox[1], y1 = t.bbox[3];
    const int n = t.bbox[2] - x0 + 1;
    rowFirst = std::min(rowFirst, y0);
    rowLast = std::max(rowLast, y1);
    // The region's own pixels (its runs) are 1, the small regions of its class in its box
    // (specks too) 2; other regions in the box are left alone. A row's runs are sorted and
    // disjoint: only those from the first ending inside the box to the last starting in it.
    for (int y = y0; y <= y1; ++y) {
      std::uint8_t* r = member_.row(y) + x0;
      std::memset(r, 0, static_cast<std::size_t>(n));
      const Span<const ComponentLabeler::Run> runs = labeler_.rowRuns(y);
      const Span<const std::int32_t> ids = labeler_.rowRunIds(y);
      const ComponentLabeler::Run* first = std::partition_point(
          runs.begin(), runs.end(), [x0](const ComponentLabeler::Run& q) { return q.x1 < x0; });
      for (auto k = static_cast<std::size_t>(first - runs.begin()); k < runs.size() && runs[k].x0 <= t.bbox[2]; ++k) {
        const int tag = ids[k] == t.componentId ? 1 : (ids[k] < 0 && runs[k].cls == label ? 2 : 0);
        if (tag != 0)
          std::memset(r + (runs[k].x0 - x0), tag, static_cast<std::size_t>(runs[k].x1 - runs[k].x0 + 1));
      }
    }
    // Erosion along the row: the pixel and both neighbours in the region (inside the box).
    for (int y = y0; y <= y1; ++y) {
      const std::uint8_t* m = member_.row(y) + x0;
      std::uint8_t* h = spread_.row(y) + x0;
      h[0] = 0;
      h[n - 1] = 0;
      for (int i = 1; i < n - 1; ++i) h[i] = static_cast<std::uint8_t>((m[i - 1] == 1) & (m[i] == 1) & (m[i + 1] == 1));
    }
    // ... and along the column (the box's first and last rows erode away).
    for (int y = y0; y <= y1; ++y) {
      std::uint8_t* e = eroded_.row(y) + x0;
      if (y == y0 || y == y1) {
        std::memset(e, 0, static_cast<std::size_t>(n));
        continue;
      }
      const std::uint8_t* a = spread_.row(y - 1) + x0;
      const std::uint8_t* h = spread_.row(y) + x0;
      const std::uint8_t* b = spread_.row(y + 1) + x0;
      for (int i = 0; i < n; ++i) e[i] = static_cast<std::uint8_t>(a[i] & h[i] & b[i]);
    }
    // Dilation along the row ...
    for (int y = y0; y <= y1; ++y) {
      const std::uint8_t* e = eroded_.row(y) + x0;
      std::uint8_t* h = spread_.row(y) + x0;
      h[0] = static_cast<std::uint8_t>(e[0] | (n > 1 ? e[1] : 0));
      h[n - 1] = static_cast<std::uint8_t>(e[n - 1] | (n > 1 ? e[n - 2] : 0));
      for (int i = 1; i < n - 1; ++i) h[i] = static_cast<std::uint8_t>(e[i - 1] | e[i] | e[i + 1]);
    }
    // ... and along the column, kept to the region's pixels; the region's other pixels and
    // the small regions around, its specks, leave the class map (the depth stage's colour
    // tests then see the pixels the candidates are made of; the first pass's regions have
    // all been described by now).
    for (int y = y0; y <= y1; ++y) {
      const std::uint8_t* a = spread_.row(y > y0 ? y - 1 : y) + x0;
      const std::uint8_t* h = spread_.row(y) + x0;
      const std::uint8_t* b = spread_.row(y < y1 ? y + 1 : y) + x0;
      const std::uint8_t* m = member_.row(y) + x0;
      std::uint8_t* o = opened_.row(y) + x0;
      std::uint8_t* map = classMap_.row(y) + x0;
      for (int i = 0; i < n; ++i) {
        const auto keep = static_cast<std::uint8_t>((m[i] == 1) & ((a[i] | h[i] | b[i]) != 0));
        o[i] = static_cast<std::uint8_t>(o[i] | (keep * label));
        map[i] = (m[i] != 0) & (keep == 0) ? std::uint8_t{0} : map[i];
      }
    }
  }
  stats.add(Counter::OpenedRegions, static_cast<std::uint32_t>(textured_.size()));
  const ComponentLabeler::Counts counts =
      openedLabeler_.label(opened_.view().asConst(), params_.minAreaPx, rowFirst, rowLast, spans);
  stats.add(Counter::DroppedComponents, static_cast<std::uint32_t>(counts.dropped));
  if (counts.truncated) stats.add(Counter::UnopenedRegions);  // never seen: see configure()
  openedIdBase_ = static_cast<int>(labeler_.components().size());
  for (const ComponentStats& c : openedLabeler_.components()) {
    Candidate* cand = filtered_.emplace();
    if (cand == nullptr) break;
    if (!describe(c, opened_.view().asConst(), *cand, stats, nullptr) ||
        static_cast<float>(cand->areaPx) < kOpenedMinFill * cand->rect.lengthPx * cand->rect.widthPx) {
      filtered_.popBack();
      continue;
    }
    cand->opened = true;
    cand->componentId = openedIdBase_ + c.id;
  }
  // opened_ is cleared for the next frame.
  for (const Textured& t : textured_) {
    for (int y = t.bbox[1]; y <= t.bbox[3]; ++y)
      std::memset(opened_.row(y) + t.bbox[0], 0, static_cast<std::size_t>(t.bbox[2] - t.bbox[0] + 1));
  }
}

namespace {

// How far (pixels) a kept candidate's rectangle reaches when it votes: one pixel, so the
// anti-aliased rim of the same object still counts as covered.
constexpr int kVoteGrowPx = 1;
// A candidate votes only if it fills at least this share of its minimum-area rectangle; a
// brick's image fills more than three quarters of it (see kOpenedMinFill).
constexpr float kVoterMinFill = 0.5f;

// Columns [lo, hi] of row y whose pixel centres lie inside the convex quad (xs, ys);
// false when the row misses it.
bool quadRowSpan(const float xs[4], const float ys[4], int y, int& lo, int& hi) {
  const double yy = y;
  double mn = 1e30, mx = -1e30;
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 1) & 3;
    const double ya = ys[i], yb = ys[j], xa = xs[i], xb = xs[j];
    if ((yy < ya && yy < yb) || (yy > ya && yy > yb)) continue;
    if (ya == yb) {
      mn = std::min(mn, std::min(xa, xb));
      mx = std::max(mx, std::max(xa, xb));
      continue;
    }
    const double x = xa + (yy - ya) / (yb - ya) * (xb - xa);
    mn = std::min(mn, x);
    mx = std::max(mx, x);
  }
  if (mn > mx) return false;
  lo = static_cast<int>(std::ceil(mn));
  hi = static_cast<int>(std::floor(mx));
  return lo <= hi;
}

}  // namespace

bool ColorStage::spansFrame(const Candidate& k) const {
  const int borders = (k.bbox[0] == 0) + (k.bbox[1] == 0) + (k.bbox[2] == width_ - 1) + (k.bbox[3] == height_ - 1);
  return borders >= 3 || static_cast<std::int64_t>(k.areaPx) * 4 > static_cast<std::int64_t>(width_) * height_;
}

ColorStage::Voter ColorStage::voterOf(const Candidate& k) const {
  Voter v;
  v.classId = k.classId;
  // A region spanning the frame may be ground (grass, sand) merged with same-coloured
  // bricks: it casts no votes, so what lies in it still goes to the depth stage.
  v.votes = !spansFrame(k);
  // Nor does one that fills less than kVoterMinFill of its rectangle (two bricks joined at
  // an angle, a brick with specks of its colour): most of that rectangle is not the region,
  // and a separate brick lying there would lose its own box (`hard`: an orange alone,
  // voted out by the rectangle of two others joined in a V, was then cut by their box).
  if (static_cast<float>(k.areaPx) < kVoterMinFill * k.rect.lengthPx * k.rect.widthPx) v.votes = false;
  v.y0 = k.bbox[1] - kVoteGrowPx;
  v.y1 = k.bbox[3] + kVoteGrowPx;
  RotatedRect grown = k.rect;
  grown.lengthPx += 2.0f * kVoteGrowPx;
  grown.widthPx += 2.0f * kVoteGrowPx;
  grown.corners(v.xs, v.ys);
  v.xMin = std::min(std::min(v.xs[0], v.xs[1]), std::min(v.xs[2], v.xs[3]));
  v.xMax = std::max(std::max(v.xs[0], v.xs[1]), std::max(v.xs[2], v.xs[3]));
  return v;
}

int ColorStage::coveredPixels(const Candidate& c) {
  // Step 4a: count c's own pixels that fall in the union of the kept candidates' vote
  // regions (see the class comment), row by row with a one-row coverage mask. c's pixels in
  // a row are its runs there (ComponentLabeler::rowRuns), so no component map is needed.
  // Only voters that can reach c's box take part: same class, voting, rows overlapping, and
  // corners' x extent within a pixel of c's columns (a row span lies between the corners'
  // x extremes, quadRowSpan), so dropping the others leaves every row's mask unchanged.
  active_.clear();
  for (std::size_t i = 0; i < voters_.size(); ++i) {
    const Voter& v = voters_[i];
    if (v.classId != c.classId || !v.votes || v.y1 < c.bbox[1] || v.y0 > c.bbox[3]) continue;
    if (v.xMax < static_cast<float>(c.bbox[0] - 1) || v.xMin > static_cast<float>(c.bbox[2] + 1)) continue;
    active_.push(static_cast<std::int32_t>(i));
  }
  if (active_.empty()) return 0;
  std::uint8_t* cover = rowCover_.data();
  int covered = 0;
  // A region of step 3e has its runs in the second labeller, under its own id there.
  const ComponentLabeler& lab = c.opened ? openedLabeler_ : labeler_;
  const int id = c.opened ? c.componentId - openedIdBase_ : c.componentId;
  for (int y = c.bbox[1]; y <= c.bbox[3]; ++y) {
    bool any = false;
    for (const std::int32_t i : active_) {
      const Voter& v = voters_[static_cast<std::size_t>(i)];
      int lo = 0, hi = -1;
      if (y < v.y0 || y > v.y1) continue;
      if (!quadRowSpan(v.xs, v.ys, y, lo, hi)) continue;
      lo = std::max(lo, c.bbox[0]);
      hi = std::min(hi, c.bbox[2]);
      if (lo > hi) continue;
      if (!any) {
        std::memset(cover + c.bbox[0], 0, static_cast<std::size_t>(c.bbox[2] - c.bbox[0] + 1));
        any = true;
      }
      std::memset(cover + lo, 1, static_cast<std::size_t>(hi - lo + 1));
    }
    if (!any) continue;
    const Span<const ComponentLabeler::Run> runs = lab.rowRuns(y);
    const Span<const std::int32_t> ids = lab.rowRunIds(y);
    for (std::size_t r = 0; r < runs.size(); ++r) {
      if (ids[r] != id) continue;
      for (int x = runs[r].x0; x <= runs[r].x1; ++x) covered += cover[x];
    }
  }
  return covered;
}

Span<const Candidate> ColorStage::process(const Frame& frame, FrameStats& stats) {
  kept_.clear();
  voters_.clear();
  filtered_.clear();
  order_.clear();
  if (width_ == 0) return kept_.span();

  // Step 1: class labels, a few table reads a pixel (RGB recordings or the camera's YUYV).
  // An RGB frame also gives each row's span of looked-up columns, all step 2 reads.
  bool ok = false;
  const RowSpan* spans = nullptr;
  if (frame.colorFormat == ColorFormat::Rgb8) {
    ok = !frame.rgb.empty() && frame.rgb.width == width_ && frame.rgb.height == height_;
    if (ok) {
      table_.labelImage(frame.rgb, classMap_.view(), rowSpans_.data());
      spans = rowSpans_.data();
    }
  } else {
    ok = table_.labelYuyvImage(frame.yuyv, classMap_.view());
  }
  if (!ok) {
    for (int y = 0; y < height_; ++y) std::memset(classMap_.row(y), 0, static_cast<std::size_t>(width_));
  }

  // Step 2: connected components of all classes at once; small regions get no id.
  const ComponentLabeler::Counts counts = labeler_.label(classMap_.view().asConst(), params_.minAreaPx, 0, -1, spans);
  stats.add(Counter::ColorComponents, static_cast<std::uint32_t>(counts.found));
  stats.add(Counter::SmallRegions, static_cast<std::uint32_t>(counts.small));
  stats.add(Counter::DroppedComponents, static_cast<std::uint32_t>(counts.dropped));

  // Step 3: contour, polygon and rectangle of each region (filtered_ has room for every id).
  textured_.clear();
  for (const ComponentStats& c : labeler_.components()) {
    Candidate* cand = filtered_.emplace();
    if (cand == nullptr) break;
    bool textured = false;
    if (describe(c, classMap_.view().asConst(), *cand, stats, &textured)) continue;
    filtered_.popBack();
    if (textured) {
      Textured* t = textured_.emplace();
      if (t == nullptr) {
        stats.add(Counter::UnopenedRegions);
        continue;
      }
      t->classId = c.classId;
      t->componentId = c.id;
      for (int k = 0; k < 4; ++k) t->bbox[k] = c.bbox[k];
    }
  }
  if (!textured_.empty()) openTextured(stats);
  stats.add(Counter::Candidates, static_cast<std::uint32_t>(filtered_.size()));

  // Step 4: region voting, largest first; ties by component id keep the order total, so the
  // result never depends on the sort's internals.
  for (std::size_t i = 0; i < filtered_.size(); ++i) order_.push(static_cast<std::int32_t>(i));
  std::sort(order_.begin(), order_.end(), [this](std::int32_t a, std::int32_t b) {
    const Candidate& ca = filtered_[static_cast<std::size_t>(a)];
    const Candidate& cb = filtered_[static_cast<std::size_t>(b)];
    return ca.areaPx != cb.areaPx ? ca.areaPx > cb.areaPx : ca.componentId < cb.componentId;
  });
  for (const std::int32_t i : order_) {
    const Candidate& c = filtered_[static_cast<std::size_t>(i)];
    const int covered = kept_.empty() ? 0 : coveredPixels(c);
    if (static_cast<double>(covered) > static_cast<double>(params_.voteMaxOverlap) * c.areaPx) {
      stats.add(Counter::VotedOut);
      continue;
    }
    // Step 5: the candidate table; when full the smaller remainder is counted and dropped.
    if (!kept_.push(c)) {
      stats.add(Counter::DroppedRegions);
      continue;
    }
    voters_.push(voterOf(c));
  }
  return kept_.span();
}

}  // namespace cuboid
