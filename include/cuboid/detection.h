// SPDX-License-Identifier: MIT
// What the detector reports for one frame (../shared/RECORDING.md "Detections").
#pragma once

#include <cstdint>

namespace cuboid {

/// Counters of one frame. Every capacity in the configuration has a counter here that goes
/// up when the capacity is reached (the work that did not fit is dropped, the frame goes on).
/// Names in the JSON output are counterName() of each entry; zero counters may be omitted.
enum class Counter : int {
  // Colour stage.
  ColorComponents,        ///< connected components found (all classes)
  DroppedComponents,      ///< components lost because the label table was full
  SmallRegions,           ///< components below the minimum area
  TexturedRegions,        ///< components whose polygon needed too many lines (grass)
  OpenedRegions,          ///< textured regions re-examined without their specks (colour step 3e)
  UnopenedRegions,        ///< textured regions beyond capacities.maxCandidates, not re-examined
  TruncatedContours,      ///< contours cut at the contour-point capacity
  Candidates,             ///< candidates after the area/shape filters
  VotedOut,               ///< candidates dropped by region voting (overlap > threshold)
  DroppedRegions,         ///< candidates lost because the candidate table was full
  // Geometry stage.
  RoisProcessed,          ///< candidate boxes examined in depth
  TooClose,               ///< ROIs whose mean depth is below the minimum: region only
  TooSmallForDepth,       ///< ROIs too small to hold their class's top face at the depth seen
  FarRois,                ///< ROIs whose every point lies beyond the confirm range: region only
  PointsUsed,             ///< depth points that entered plane fitting
  DroppedPoints,          ///< ROI points beyond the point capacity
  PlanesFound,            ///< planes extracted (all ROIs)
  PlaneCapacityReached,   ///< ROIs that hit the plane capacity
  FrameGroundFallback,    ///< ROIs that used the frame's ground plane
  NoGround,               ///< ROIs with no usable ground plane at all
  Clusters,               ///< clusters examined as brick tops
  DroppedClusters,        ///< clusters lost to the cluster capacity
  RejectedHeight,         ///< clusters whose height above ground fits no brick level
  RejectedArea,           ///< clusters whose outline does not fit the class's L x W
  RejectedPartial,        ///< clusters cut by the ROI or image border (top not fully seen)
  RejectedTilt,           ///< clusters whose surface is not parallel to the ground
  RejectedHidden,         ///< colour-fitted tops mostly covered by other colours in the image
  RejectedSpill,          ///< colour-fitted tops whose colour runs on around them (a larger object)
  SplitClusters,          ///< oversized clusters split into touching same-colour bricks
  LevelSplitClusters,     ///< clusters over two stack levels tested level by level
  RejectedRange,          ///< clusters beyond geometry.maxConfirmRangeM (left as regions)
  JoinedPieces,           ///< pairs of failed clusters tested as one top cut by a plate
  JoinedCandidates,       ///< pairs of unconfirmed same-class boxes verified as one box
  NoisierDepth,           ///< frames whose ground showed more depth noise than configured
  // Output.
  BadFrameSize,           ///< frames whose images do not have the calibration's sizes
  DuplicateDetections,    ///< detections merged because two candidates confirmed one top
  DroppedDetections,      ///< detections beyond the output capacity
  DroppedOutputRegions,   ///< unconfirmed regions beyond the output capacity
  kCount
};

/// snake_case name used in the `stats` object, e.g. "dropped_regions".
const char* counterName(Counter c);

/// Per-stage wall time, milliseconds.
enum class Stage : int { Color, Geometry, Total, kCount };
const char* stageName(Stage s);

/// A confirmed brick top.
struct Detection {
  int classId = -1;              ///< index into Config::classes
  float centerM[3] = {0, 0, 0};  ///< top-face centre, depth camera frame, metres
  float pixel[2] = {0, 0};       ///< centre projected into the colour image, pixels
  float sizeM[2] = {0, 0};       ///< measured top-face length >= width, metres
  float yawRad = 0;              ///< long axis angle in the ground plane, radians, (-pi/2, pi/2]
  float heightM = 0;             ///< top face above ground, metres
  float score = 0;               ///< 0..1, higher is more certain
  float cornersPx[4][2] = {};    ///< top-face rectangle corners projected into the colour image
};

/// A colour candidate that geometry did not confirm.
struct Region {
  int classId = -1;
  int bbox[4] = {0, 0, 0, 0};  ///< x0 y0 x1 y1 in colour pixels, inclusive
};

/// Counters and timings of one frame (fixed arrays, no heap).
struct FrameStats {
  std::uint32_t counters[static_cast<int>(Counter::kCount)] = {};
  double stageMs[static_cast<int>(Stage::kCount)] = {};

  void reset() { *this = FrameStats{}; }
  void add(Counter c, std::uint32_t n = 1) { counters[static_cast<int>(c)] += n; }
  std::uint32_t get(Counter c) const { return counters[static_cast<int>(c)]; }
};

}  // namespace cuboid

#include "cuboid/span.h"

namespace cuboid {

/// Everything the detector reports for one frame. The spans point into the detector's own
/// storage and stay valid until its next process() call.
struct FrameResult {
  std::uint32_t frame = 0;
  double ms = 0;  ///< processing time of the frame
  Span<const Detection> detections;
  Span<const Region> regions;
  FrameStats stats;
};

}  // namespace cuboid
