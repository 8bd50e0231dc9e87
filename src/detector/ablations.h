// SPDX-License-Identifier: MIT
// Ablations of the detector (issue 8): colour-only and depth-only variants, same interface.
#pragma once

#include <memory>

#include "cuboid/camera.h"
#include "cuboid/config.h"
#include "cuboid/detector.h"
#include "cuboid/status.h"

namespace cuboid {

/// Colour only: the full colour stage (labels, components, contours, area and shape filters,
/// region voting), NO geometric verification. Every candidate becomes a detection whose
/// centre is the ray through its minimum-area rectangle's centre (colour pixel -> colour
/// camera ray -> depth frame) intersected with the frame's ground plane raised by the
/// class height (GeometryStage::beginFrame). Without a frame ground (or a ray that misses
/// the raised plane in front of the camera) the candidate is reported as a region.
/// Detection fields: centre (depth frame, metres), pixel = rectangle centre, size = the
/// rectangle's sides scaled by depth / fx (metres), yaw = 0, height = class height,
/// score = 0.5 (nothing was verified). Memory: sized in create(); process() never
/// allocates. Errors: as Detector::create (config and calibration validation).
Result<std::unique_ptr<Detector>> createColorOnlyDetector(const Config& config, const CameraCalibration& calib);

/// Depth only: planes and clusters over the WHOLE frame with the GeometryStage machinery
/// (one ROI covering the whole colour image, per class, without the class map), then the
/// colour is read afterwards: a geometric top of class k is kept only if most labelled
/// pixels in a window around its projected centre (half the top's width, in colour pixels)
/// carry class k. The ROI point target is raised to capacities.maxRoiPoints so the whole
/// frame is sampled about as densely as one candidate box of the full detector.
/// Memory and errors as createColorOnlyDetector.
Result<std::unique_ptr<Detector>> createDepthOnlyDetector(const Config& config, const CameraCalibration& calib);

}  // namespace cuboid
