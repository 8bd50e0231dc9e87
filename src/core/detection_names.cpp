// SPDX-License-Identifier: MIT
// Names of the frame counters and stages as they appear in the JSON output.
#include "cuboid/detection.h"

namespace cuboid {

const char* counterName(Counter c) {
  switch (c) {
    case Counter::ColorComponents: return "components";
    case Counter::DroppedComponents: return "dropped_components";
    case Counter::SmallRegions: return "small_regions";
    case Counter::TexturedRegions: return "textured_regions";
    case Counter::OpenedRegions: return "opened_regions";
    case Counter::UnopenedRegions: return "unopened_regions";
    case Counter::TruncatedContours: return "truncated_contours";
    case Counter::Candidates: return "candidates";
    case Counter::VotedOut: return "voted_out";
    case Counter::DroppedRegions: return "dropped_regions";
    case Counter::RoisProcessed: return "rois";
    case Counter::TooClose: return "too_close";
    case Counter::TooSmallForDepth: return "too_small_for_depth";
    case Counter::PointsUsed: return "points_used";
    case Counter::DroppedPoints: return "dropped_points";
    case Counter::PlanesFound: return "planes";
    case Counter::PlaneCapacityReached: return "plane_capacity_reached";
    case Counter::FrameGroundFallback: return "frame_ground_fallback";
    case Counter::NoGround: return "no_ground";
    case Counter::Clusters: return "clusters";
    case Counter::DroppedClusters: return "dropped_clusters";
    case Counter::RejectedHeight: return "rejected_height";
    case Counter::RejectedArea: return "rejected_area";
    case Counter::RejectedPartial: return "rejected_partial";
    case Counter::RejectedTilt: return "rejected_tilt";
    case Counter::RejectedHidden: return "rejected_hidden";
    case Counter::RejectedSpill: return "rejected_spill";
    case Counter::SplitClusters: return "split_clusters";
    case Counter::LevelSplitClusters: return "level_split_clusters";
    case Counter::RejectedRange: return "rejected_range";
    case Counter::FarRois: return "far_rois";
    case Counter::JoinedPieces: return "joined_pieces";
    case Counter::JoinedCandidates: return "joined_candidates";
    case Counter::NoisierDepth: return "noisier_depth";
    case Counter::BadFrameSize: return "bad_frame_size";
    case Counter::DuplicateDetections: return "duplicate_detections";
    case Counter::DroppedDetections: return "dropped_detections";
    case Counter::DroppedOutputRegions: return "dropped_output_regions";
    case Counter::kCount: break;
  }
  return "unknown";
}

const char* stageName(Stage s) {
  switch (s) {
    case Stage::Color: return "color";
    case Stage::Geometry: return "geometry";
    case Stage::Total: return "total";
    case Stage::kCount: break;
  }
  return "unknown";
}

}  // namespace cuboid
