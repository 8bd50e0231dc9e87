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
  int maxPolygonVertices = 20;   ///< more vertices than this = texture (grass), dropped
  float raggedMinFill = 0.65f;   ///< ... unless the region fills this share of its rectangle
  float voteMaxOverlap = 0.10f;  ///< region voting: drop a candidate covered more than this
  float roiEnlarge = 0.25f;      ///< candidate box grown by this fraction a side for depth
  int roiMarginPx = 6;           ///< ... and by at least this many pixels
};

/// Geometry stage parameters (src/geometry/geometry_stage.h). Distances in metres, in the
/// depth camera frame (x right, y down, z forward). Depth noise is modelled as an RMS that
/// grows with z^2 (stereo: dz = z^2 * subpixel / (f * B), ../shared/D435.md sec. 6); every
/// threshold below that says "+ noise" adds noiseSigmas * noiseRmsAt1mM * z^2 at the
/// point's depth z, so the tests stay meaningful from 0.3 m to 6 m.
struct GeometryParams {
  float planeDistanceM = 0.015f;    ///< RANSAC inlier distance without noise (d_th), (0, 1]
  float maxPlaneDistanceM = 0.07f;  ///< cap on inlier distance incl. noise (< brick height / 2)
  float noiseRmsAt1mM = 0.004f;     ///< depth RMS at 1 m; grows with z^2 (D435.md sec. 6)
  float noiseSigmas = 2.5f;         ///< how many RMS a point may deviate, [0.5, 10]
  float maxNoiseGain = 3.0f;        ///< a frame whose ground shows more noise than noiseRmsAt1mM
                                    ///< uses the measured value, up to this many times it (1: off)
  float ransacConfidence = 0.999f;  ///< p in iter >= ln(1-p)/ln(1-w^n)
  int ransacMaxIterations = 200;    ///< hard cap of hypotheses per plane
  int ransacEvalPoints = 600;       ///< hypotheses are scored on at most this many points
  int minPlaneInliers = 30;         ///< smaller planes are not extracted
  float clusterToleranceM = 0.03f;  ///< Euclidean clustering neighbour distance (+ spacing, noise)
  int minClusterPoints = 20;        ///< smaller clusters are not tested
  float minDepthM = 0.30f;          ///< ROIs nearer than this on average: region only
  float maxDepthM = 8.0f;           ///< depth beyond this is ignored
  float maxConfirmRangeM = 6.5f;    ///< tops farther than this (metres from the depth camera)
                                    ///< are not confirmed: the noise is too large there
  float heightToleranceM = 0.03f;   ///< top face may sit this much below k*h (foam, uneven ground)
  float sizeToleranceFrac = 0.20f;  ///< allowed relative error of measured length and width
  float sizeToleranceM = 0.03f;     ///< ... plus this absolute error (edges, registration)
  float maxCentreShiftM = 0.05f;    ///< a top shorter than its class by d may be partly hidden,
                                    ///< its centre d/2 off: d at most 2x this (+ noise)
  float areaToleranceFrac = 0.35f;  ///< allowed relative error of the outline area vs L x W
  float maxTiltRad = 0.26f;         ///< top face / ROI ground vs ground: max angle (15 deg)
  float groundMatchM = 0.06f;       ///< local ground searched this far (+ noise) from the frame ground
  int maxStackLevels = 3;           ///< brick on brick: heights h, 2h, ... up to this
  float silhouetteNoiseRatio = 1.5f;  ///< noiseSigmas x depth noise above this many brick
                                      ///< heights: centre from the whole silhouette (see README)
  float colorFitMaxShiftM = 0.15f;  ///< a confirmed top's pose is refined on the colour mask by up
                                    ///< to this (0: off)
  float colorFitMinRangeM = 2.5f;   ///< ... for tops at least this far from the camera
  int maxSplitBricks = 3;           ///< an oversized top may be this many touching bricks (1: off)
  float maxPlateGapM = 0.2f;        ///< a top cut in two by a plate of another colour (a white
                                    ///< magnet plate) is rejoined across a gap up to this (0: off)
  int roiPointStride = 1;           ///< smallest stride over depth pixels inside an ROI
  int roiTargetPoints = 3000;       ///< the ROI stride is raised until at most this many cells
  int groundSampleStride = 8;       ///< whole-frame ground estimate: every n-th pixel
  int edgeMarginPx = 2;             ///< tops within this of the colour image border: partial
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
