// SPDX-License-Identifier: MIT
// The built-in configuration and its range checks.
#include "cuboid/config.h"

#include <cmath>

namespace cuboid {

Config Config::defaults() {
  Config c;
  // Sizes from ../shared/BRICKS.md (MBZIRC 2020 Challenge 2); hue ranges are the teams'
  // OpenCV-scale ranges quoted there, narrowed where neighbours overlap. Green starts at 56,
  // not the teams' 44: grass (yellow-green, hue ~40-53 with saturation as high as a painted
  // brick's) otherwise forms one frame-wide green region that swallows green bricks
  // (measured on the synth "medium"/"hard" grass scenes: 4 of 181 bricks lost at 44, none at 56).
  c.classes = {
      {"red", {HsvBox{170, 8, 90, 255, 50, 255}}, 0.30f, 0.20f, 0.20f, Rgb8{230, 40, 40}},
      {"green", {HsvBox{56, 89, 80, 255, 40, 255}}, 0.60f, 0.20f, 0.20f, Rgb8{40, 200, 60}},
      {"blue", {HsvBox{90, 125, 90, 255, 40, 255}}, 1.20f, 0.20f, 0.20f, Rgb8{40, 90, 230}},
      {"orange", {HsvBox{9, 25, 120, 255, 80, 255}}, 1.80f, 0.20f, 0.20f, Rgb8{250, 140, 20}},
  };
  return c;
}

int Config::classIndex(const std::string& name) const {
  for (std::size_t i = 0; i < classes.size(); ++i) {
    if (classes[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

Status checkRange(const char* key, double value, double lo, double hi) {
  if (!std::isfinite(value) || value < lo || value > hi)
    return Status::error(Errc::OutOfRange, "%s = %g is outside [%g, %g]", key, value, lo, hi);
  return Status::ok();
}

}  // namespace

Status Config::validate() const {
  if (classes.empty()) return Status::error(Errc::InvalidArgument, "classes: at least one brick class is needed");
  if (classes.size() > 32) return Status::error(Errc::OutOfRange, "classes: %zu classes, at most 32", classes.size());
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const BrickClass& k = classes[i];
    if (k.name.empty() || k.name.size() > 31)
      return Status::error(Errc::InvalidArgument, "classes[%zu].name must have 1..31 characters", i);
    for (std::size_t j = 0; j < i; ++j) {
      if (classes[j].name == k.name)
        return Status::error(Errc::InvalidArgument, "classes[%zu].name \"%s\" is used twice", i, k.name.c_str());
    }
    if (k.hsv.empty() || k.hsv.size() > 8)
      return Status::error(Errc::InvalidArgument, "classes[%zu] (%s).hsv needs 1..8 boxes", i, k.name.c_str());
    for (std::size_t b = 0; b < k.hsv.size(); ++b) {
      const HsvBox& h = k.hsv[b];
      if (h.hMin < 0 || h.hMin > 180 || h.hMax < 0 || h.hMax > 180 || h.sMin < 0 || h.sMax > 255 || h.sMin > h.sMax ||
          h.vMin < 0 || h.vMax > 255 || h.vMin > h.vMax)
        return Status::error(Errc::OutOfRange,
                             "classes[%zu] (%s).hsv[%zu]: need 0<=h<=180, 0<=sMin<=sMax<=255, 0<=vMin<=vMax<=255", i,
                             k.name.c_str(), b);
    }
    if (!(k.lengthM > 0 && k.widthM > 0 && k.heightM > 0 && k.lengthM <= 10 && k.widthM <= 10 && k.heightM <= 10))
      return Status::error(Errc::OutOfRange, "classes[%zu] (%s): length, width, height must be in (0, 10] m", i,
                           k.name.c_str());
    if (k.widthM > k.lengthM)
      return Status::error(Errc::InvalidArgument, "classes[%zu] (%s): width %g m exceeds length %g m", i,
                           k.name.c_str(), static_cast<double>(k.widthM), static_cast<double>(k.lengthM));
  }
  CUBOID_TRY(checkRange("color.minAreaPx", color.minAreaPx, 1, 1e7));
  CUBOID_TRY(checkRange("color.polygonEpsilonPx", color.polygonEpsilonPx, 0.1, 100));
  CUBOID_TRY(checkRange("color.maxPolygonVertices", color.maxPolygonVertices, 3, 10000));
  CUBOID_TRY(checkRange("color.raggedMinFill", color.raggedMinFill, 0, 2));
  CUBOID_TRY(checkRange("color.voteMaxOverlap", color.voteMaxOverlap, 0, 1));
  CUBOID_TRY(checkRange("color.roiEnlarge", color.roiEnlarge, 0, 4));
  CUBOID_TRY(checkRange("color.roiMarginPx", color.roiMarginPx, 0, 1000));
  CUBOID_TRY(checkRange("geometry.planeDistanceM", geometry.planeDistanceM, 1e-4, 1));
  CUBOID_TRY(checkRange("geometry.maxPlaneDistanceM", geometry.maxPlaneDistanceM, 1e-4, 1));
  CUBOID_TRY(checkRange("geometry.noiseRmsAt1mM", geometry.noiseRmsAt1mM, 0, 0.5));
  CUBOID_TRY(checkRange("geometry.noiseSigmas", geometry.noiseSigmas, 0.5, 10));
  CUBOID_TRY(checkRange("geometry.ransacConfidence", geometry.ransacConfidence, 0.5, 0.999999));
  CUBOID_TRY(checkRange("geometry.ransacMaxIterations", geometry.ransacMaxIterations, 1, 100000));
  CUBOID_TRY(checkRange("geometry.ransacEvalPoints", geometry.ransacEvalPoints, 16, 1e7));
  CUBOID_TRY(checkRange("geometry.minPlaneInliers", geometry.minPlaneInliers, 3, 1e7));
  CUBOID_TRY(checkRange("geometry.clusterToleranceM", geometry.clusterToleranceM, 1e-4, 1));
  CUBOID_TRY(checkRange("geometry.minClusterPoints", geometry.minClusterPoints, 3, 1e7));
  CUBOID_TRY(checkRange("geometry.minDepthM", geometry.minDepthM, 0, 100));
  CUBOID_TRY(checkRange("geometry.maxDepthM", geometry.maxDepthM, 0.01, 100));
  CUBOID_TRY(checkRange("geometry.maxConfirmRangeM", geometry.maxConfirmRangeM, 0.01, 100));
  CUBOID_TRY(checkRange("geometry.heightToleranceM", geometry.heightToleranceM, 0, 1));
  CUBOID_TRY(checkRange("geometry.sizeToleranceFrac", geometry.sizeToleranceFrac, 0, 1));
  CUBOID_TRY(checkRange("geometry.sizeToleranceM", geometry.sizeToleranceM, 0, 1));
  CUBOID_TRY(checkRange("geometry.maxCentreShiftM", geometry.maxCentreShiftM, 0, 10));
  CUBOID_TRY(checkRange("geometry.areaToleranceFrac", geometry.areaToleranceFrac, 0, 10));
  CUBOID_TRY(checkRange("geometry.maxTiltRad", geometry.maxTiltRad, 0.001, 1.2));
  CUBOID_TRY(checkRange("geometry.groundMatchM", geometry.groundMatchM, 0.001, 1));
  CUBOID_TRY(checkRange("geometry.maxStackLevels", geometry.maxStackLevels, 1, 16));
  CUBOID_TRY(checkRange("geometry.silhouetteNoiseRatio", geometry.silhouetteNoiseRatio, 0, 1000));
  CUBOID_TRY(checkRange("geometry.colorFitMaxShiftM", geometry.colorFitMaxShiftM, 0, 1));
  CUBOID_TRY(checkRange("geometry.colorFitMinRangeM", geometry.colorFitMinRangeM, 0, 100));
  CUBOID_TRY(checkRange("geometry.maxSplitBricks", geometry.maxSplitBricks, 1, 8));
  CUBOID_TRY(checkRange("geometry.maxNoiseGain", geometry.maxNoiseGain, 1, 10));
  CUBOID_TRY(checkRange("geometry.maxPlateGapM", geometry.maxPlateGapM, 0, 1));
  CUBOID_TRY(checkRange("geometry.roiPointStride", geometry.roiPointStride, 1, 64));
  CUBOID_TRY(checkRange("geometry.roiTargetPoints", geometry.roiTargetPoints, 64, 1 << 22));
  CUBOID_TRY(checkRange("geometry.groundSampleStride", geometry.groundSampleStride, 1, 256));
  CUBOID_TRY(checkRange("geometry.edgeMarginPx", geometry.edgeMarginPx, 0, 1000));
  if (geometry.maxPlaneDistanceM < geometry.planeDistanceM)
    return Status::error(Errc::InvalidArgument, "geometry.maxPlaneDistanceM must be at least geometry.planeDistanceM");
  if (geometry.minDepthM >= geometry.maxDepthM)
    return Status::error(Errc::InvalidArgument, "geometry.minDepthM must be below geometry.maxDepthM");
  CUBOID_TRY(checkRange("capacities.maxComponents", capacities.maxComponents, 1, 1 << 24));
  CUBOID_TRY(checkRange("capacities.maxContourPoints", capacities.maxContourPoints, 8, 1 << 24));
  CUBOID_TRY(checkRange("capacities.maxCandidates", capacities.maxCandidates, 1, 1 << 16));
  CUBOID_TRY(checkRange("capacities.maxRoiPoints", capacities.maxRoiPoints, 16, 1 << 24));
  CUBOID_TRY(checkRange("capacities.maxPlanes", capacities.maxPlanes, 1, 64));
  CUBOID_TRY(checkRange("capacities.maxClusters", capacities.maxClusters, 1, 1 << 16));
  CUBOID_TRY(checkRange("capacities.maxDetections", capacities.maxDetections, 1, 1 << 16));
  CUBOID_TRY(checkRange("capacities.maxRegions", capacities.maxRegions, 0, 1 << 16));
  return Status::ok();
}

}  // namespace cuboid
