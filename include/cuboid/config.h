// SPDX-License-Identifier: MIT
// Configuration of the detector: brick classes, stage parameters and capacities.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cuboid/image_view.h"
#include "cuboid/status.h"

namespace cuboid {

/// An HSV box on OpenCV's 8-bit scale: H 0..180, S and V 0..255, all bounds inclusive.
/// The hue range wraps when hMin > hMax (red: hMin 170, hMax 8 covers 170..180 and 0..8).
struct HsvBox {
  int hMin = 0, hMax = 180;
  int sMin = 0, sMax = 255;
  int vMin = 0, vMax = 255;
};

/// One kind of cuboid: a colour and a size.
struct BrickClass {
  std::string name;          ///< as written in the output, e.g. "red"
  std::vector<HsvBox> hsv;   ///< a pixel belongs to the class if it is in any box
  float lengthM = 0.30f;     ///< top face long side
  float widthM = 0.20f;      ///< top face short side
  float heightM = 0.20f;     ///< brick height
  Rgb8 drawColor{255, 0, 0}; ///< overlay colour
};

/// Colour stage parameters.
struct ColorParams {
  int minAreaPx = 60;            ///< components smaller than this are dropped
  float polygonEpsilonPx = 3.0f; ///< Douglas-Peucker tolerance
  int maxPolygonVertices = 16;   ///< more vertices than this = texture (grass), dropped
  float voteMaxOverlap = 0.10f;  ///< region voting: drop a candidate covered more than this
  float roiEnlarge = 0.25f;      ///< candidate box grown by this fraction a side for depth
  int roiMarginPx = 6;           ///< ... and by at least this many pixels
};

/// Geometry stage parameters.
struct GeometryParams {
  float planeDistanceM = 0.02f;     ///< RANSAC inlier distance at 1 m (d_th)
  float noiseRmsAt1mM = 0.004f;     ///< depth RMS at 1 m; grows with z^2 (D435.md sec. 6)
  float ransacConfidence = 0.999f;  ///< p in iter >= ln(1-p)/ln(1-w^n)
  int ransacMaxIterations = 200;
  int minPlaneInliers = 30;
  float clusterToleranceM = 0.03f;  ///< Euclidean clustering neighbour distance
  int minClusterPoints = 20;
  float minDepthM = 0.30f;          ///< ROIs nearer than this on average: region only
  float maxDepthM = 8.0f;           ///< depth beyond this is ignored
  float areaToleranceFrac = 0.35f;  ///< allowed relative area error of the top face
  int maxStackLevels = 3;           ///< brick on brick: heights h, 2h, ... up to this
  int roiPointStride = 1;           ///< sample every n-th depth pixel inside an ROI
  int groundSampleStride = 8;       ///< whole-frame ground estimate: every n-th pixel
  std::uint32_t seed = 1;           ///< RANSAC seed (same seed -> same output)
};

/// Explicit caps on everything that could grow with the scene. When one is reached the
/// detector counts it (FrameStats) and goes on.
struct Capacities {
  int maxComponents = 4096;      ///< connected components a frame (all classes)
  int maxContourPoints = 4096;   ///< points of one traced contour
  int maxCandidates = 64;        ///< colour candidates a frame
  int maxRoiPoints = 40000;      ///< depth points in one ROI
  int maxPlanes = 4;             ///< planes extracted in one ROI
  int maxClusters = 32;          ///< clusters in one ROI
  int maxDetections = 32;        ///< detections a frame
  int maxRegions = 64;           ///< unconfirmed regions a frame
};

struct Config {
  std::vector<BrickClass> classes;
  ColorParams color;
  GeometryParams geometry;
  Capacities capacities;

  /// The built-in default: the four MBZIRC classes of ../shared/BRICKS.md.
  static Config defaults();
  /// Index of the class called `name`, or -1.
  int classIndex(const std::string& name) const;
  /// Range checks of every field; the message names the key, e.g. "color.minAreaPx".
  Status validate() const;
};

}  // namespace cuboid
