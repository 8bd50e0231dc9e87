// SPDX-License-Identifier: MIT
// Detector: the method's flow, colour candidates -> depth verification -> detections.
#include "cuboid/detector.h"

#include <cmath>

#include "color/color_stage.h"
#include "core/fixed_vector.h"
#include "detector/detector_base.h"
#include "geometry/geometry_stage.h"

namespace cuboid {
namespace {

// The full method. Validation, output tables, the frame-size check and the result come
// from detail::DetectorBase (shared with the ablations); the stages live here.
class DetectorImpl final : public detail::DetectorBase {
public:
  Status init(const Config& config, const CameraCalibration& calib) {
    CUBOID_TRY(initBase(config, calib));
    CUBOID_TRY(color_.configure(config_, calib_.color.width, calib_.color.height));
    CUBOID_TRY(geometry_.configure(config_, calib_));
    roiTops_.init(static_cast<std::size_t>(config_.capacities.maxClusters));
    return Status::ok();
  }

  FrameResult process(const Frame& frame) override {
    const auto t0 = Clock::now();
    // Step 0: a frame that does not match the calibration cannot be mapped between the
    // two images; beginFrame() counts BadFrameSize instead of guessing.
    if (!beginFrame(frame)) return finish(frame, t0);

    // Step 1: colour candidates (labelling, components, contours, area, voting).
    const Span<const Candidate> candidates = color_.process(frame, stats_);
    stats_.stageMs[static_cast<int>(Stage::Color)] = msSince(t0);

    // Step 2: each candidate's enlarged box in depth. The frame's ground plane is only
    // estimated when some candidate needs it, so empty frames stay cheap.
    const auto t1 = Clock::now();
    if (!candidates.empty()) {
      geometry_.beginFrame(frame.depth, stats_);
      for (const Candidate& c : candidates) verifyCandidate(c, frame);
    }
    stats_.stageMs[static_cast<int>(Stage::Geometry)] = msSince(t1);
    return finish(frame, t0);
  }

private:
  void verifyCandidate(const Candidate& c, const Frame& frame) {
    RoiRequest req;
    req.classId = c.classId;
    for (int i = 0; i < 4; ++i) req.colorRoi[i] = c.roi[i];
    req.classMap = color_.classMap();
    roiTops_.clear();
    const RoiOutcome outcome = geometry_.verify(req, frame.depth, roiTops_, stats_);
    if (outcome == RoiOutcome::Confirmed && !roiTops_.empty()) {
      for (const Detection& d : roiTops_) mergeDetection(d);
      return;
    }
    addRegion(c.classId, c.bbox);
  }

  // Two candidates (e.g. a brick split by its magnet plate) can confirm the same top: keep
  // the better-scored one when centres are closer than half the brick's width.
  void mergeDetection(const Detection& d) {
    const float minSep = 0.5f * config_.classes[static_cast<std::size_t>(d.classId)].widthM;
    for (Detection& kept : detections_) {
      if (kept.classId != d.classId) continue;
      const float dx = kept.centerM[0] - d.centerM[0], dy = kept.centerM[1] - d.centerM[1],
                  dz = kept.centerM[2] - d.centerM[2];
      if (dx * dx + dy * dy + dz * dz < minSep * minSep) {
        stats_.add(Counter::DuplicateDetections);
        if (d.score > kept.score) kept = d;
        return;
      }
    }
    addDetection(d);
  }

  ColorStage color_;
  GeometryStage geometry_;
  FixedVector<Detection> roiTops_;
};

}  // namespace

Result<std::unique_ptr<Detector>> Detector::create(const Config& config, const CameraCalibration& calib) {
  return detail::makeDetector<DetectorImpl>(config, calib);
}

}  // namespace cuboid
