// SPDX-License-Identifier: MIT
// ColorStage: colour image -> brick-coloured candidate regions (labels, components, contours, voting).
#pragma once

#include <cstdint>

#include "color/class_table.h"
#include "color/components.h"
#include "color/contour.h"
#include "core/fixed_vector.h"
#include "cuboid/config.h"
#include "cuboid/detection.h"
#include "cuboid/frame.h"
#include "cuboid/image_view.h"
#include "cuboid/span.h"
#include "cuboid/status.h"

namespace cuboid {

/// One colour region that passed the area and shape filters and region voting.
/// Coordinates are colour-image pixels (x right, y down), pixel centres at integers.
struct Candidate {
  int classId = -1;      ///< index into Config::classes
  int componentId = -1;  ///< id in ColorStage::componentMap() of this frame
  int areaPx = 0;        ///< pixels of the region
  int bbox[4] = {0, 0, 0, 0};  ///< x0 y0 x1 y1, inclusive
  float centroid[2] = {0, 0};  ///< mean pixel position
  RotatedRect rect;            ///< minimum-area rectangle of the region's pixel squares
  float momentAngleRad = 0;    ///< major axis from second moments, (-pi/2, pi/2]
  int roi[4] = {0, 0, 0, 0};   ///< bbox grown by max(roiMarginPx, roiEnlarge x side) a side, clipped
  int polygonVertices = 0;     ///< vertices of the Douglas-Peucker polygon of the outer contour
  bool opened = false;         ///< found in a textured region once its specks were removed (step 3e)
};

/// The colour stage. configure() sizes all memory; process() then never allocates.
///
/// Pipeline of process() (numbered as in color_stage.cpp):
///  1. label every pixel with its class (ClassTable: exact HSV boxes, a few table reads a pixel);
///  2. 8-connected components per class (ComponentLabeler), regions < minAreaPx dropped;
///     of each row it reads only the span step 1 looked up (RowSpan; the rest is 0);
///     the stage reads regions through their runs and the class map only, so the labeller's
///     32-bit component map is painted only when componentMap() is called (debug, tests);
///  3. outer contour -> Douglas-Peucker polygon; more than maxPolygonVertices = texture
///     (grass), dropped; minimum-area rectangle from the convex hull (rotating calipers);
///  3e. a textured region may be a brick merged with specks of its class on the ground
///     (sand read as orange, grass as green, under another white balance): its pixels are
///     opened (3x3 erosion, then dilation within it), the solid regions left are described
///     as in step 3 and kept if they fill 0.72 of their rectangle; its specks (and the small
///     regions of its class in its box) leave the class map;
///  4. region voting, largest first: a candidate is kept only if at most voteMaxOverlap of its
///     pixels are covered by candidates of the SAME class kept before it, where a kept
///     candidate covers its minimum-area rectangle grown by one pixel. This is the thesis
///     rule (earlier, larger regions vote) made tighter on purpose:
///       - same class, rectangle: fragments of one brick enclosed by it (a plate of the same
///         class cut off by a ring of another shade, highlight islands) send no second ROI,
///         while a separate brick of that class lying next to it (outside its rectangle,
///         but inside its enlarged box) survives; with the enlarged boxes voting, such
///         neighbours were lost (synth "medium"/"far": ~35 % of bricks);
///       - other classes never vote: a frame-wide region of one class (grass labelled green,
///         sand near orange) would otherwise erase every brick of another class inside its
///         rectangle; a stray region of another class inside a brick costs only one extra
///         ROI, which the depth stage rejects by size;
///       - a region filling less than half its rectangle (bricks joined at an angle, a brick
///         with specks of its colour) does not vote: most of its rectangle is not its own.
///  5. up to maxCandidates kept candidates, largest first.
class ColorStage {
public:
  /// Sizes all memory for width x height colour frames. Errors: InvalidArgument /
  /// OutOfRange / Unsupported from the configuration (message names the field).
  Status configure(const Config& config, int width, int height);

  /// One frame, RGB or YUYV (Frame::colorFormat). Returns candidates after the area/shape
  /// filters and voting, largest first (ties: lower componentId). The span stays valid until
  /// the next call. No heap. A colour image of another size (or an odd-width YUYV one)
  /// gives no candidates and empty maps. Counters: ColorComponents, DroppedComponents,
  /// SmallRegions, TexturedRegions, OpenedRegions, UnopenedRegions, TruncatedContours,
  /// Candidates, VotedOut, DroppedRegions.
  Span<const Candidate> process(const Frame& frame, FrameStats& stats);

  /// Last frame: class index + 1 per pixel, 0 for none.
  ImageView<const std::uint8_t> classMap() const { return classMap_.view(); }
  /// Last frame: component id per pixel (Candidate::componentId), -1 for none, a small
  /// region, or one beyond capacities.maxComponents. Painted on the first call after
  /// process() (ComponentLabeler::componentMap), not by process() itself. Regions found
  /// in step 3e (Candidate::opened) have ids past components().size() and are not in it.
  ImageView<const std::int32_t> componentMap() const { return labeler_.componentMap(); }
  /// Statistics of the last frame's components (by component id).
  Span<const ComponentStats> components() const { return labeler_.components(); }
  const ClassTable& classTable() const { return table_; }
  int width() const { return width_; }
  int height() const { return height_; }

private:
  /// What a kept candidate needs to vote, computed once when it is kept (step 4).
  struct Voter {
    int classId = -1;
    bool votes = false;         ///< false for a candidate spanning the frame (spansFrame)
    int y0 = 0, y1 = 0;         ///< rows its grown rectangle may reach (bbox +- the grow)
    float xMin = 0, xMax = 0;   ///< x extent of the grown rectangle's corners
    float xs[4] = {}, ys[4] = {};  ///< the grown rectangle's corners
  };

  /// Steps 3a-3d on region c of `map`; *textured (if given) tells a region dropped as texture.
  bool describe(const ComponentStats& c, const ImageView<const std::uint8_t>& map, Candidate& out, FrameStats& stats,
                bool* textured);
  /// Step 3e over the textured regions of this frame (textured_).
  void openTextured(FrameStats& stats);
  int coveredPixels(const Candidate& c);
  /// True for a candidate covering a quarter of the frame or touching three borders: it
  /// may be ground merged with bricks, and casts no votes.
  bool spansFrame(const Candidate& k) const;
  Voter voterOf(const Candidate& k) const;

  ColorParams params_;
  int width_ = 0, height_ = 0;
  ClassTable table_;
  Image<std::uint8_t> classMap_;
  FixedVector<RowSpan> rowSpans_;   ///< step 1: each row's columns that may hold labels
  ComponentLabeler labeler_;
  /// Step 3e: the textured regions (class, box), their opened pixels and their components.
  struct Textured {
    int classId = -1;
    int componentId = -1;
    int bbox[4] = {0, 0, 0, 0};
  };
  FixedVector<Textured> textured_;
  Image<std::uint8_t> eroded_;   ///< written and read inside the boxes only
  Image<std::uint8_t> spread_;   ///< the row step of the erosion and dilation, likewise
  Image<std::uint8_t> member_;   ///< 1: the region being opened, 2: small regions of its class; likewise
  Image<std::uint8_t> opened_;   ///< zero outside the boxes of the frame being processed
  FixedVector<RowSpan> openedSpans_;  ///< step 3e: each row's columns the boxes cover
  ComponentLabeler openedLabeler_;
  int openedIdBase_ = 0;         ///< componentId of the first region found in step 3e
  FixedVector<PointI> contour_;
  FixedVector<std::uint8_t> keep_;
  FixedVector<std::int32_t> stack_;
  FixedVector<std::int32_t> rowMin_, rowMax_;
  FixedVector<PointI> hull_;
  FixedVector<Candidate> filtered_;
  FixedVector<std::int32_t> order_;
  FixedVector<Candidate> kept_;
  FixedVector<Voter> voters_;          ///< one per kept_ entry, same index
  FixedVector<std::int32_t> active_;   ///< voters_ that may cover the candidate being voted on
  FixedVector<std::uint8_t> rowCover_;
};

}  // namespace cuboid
