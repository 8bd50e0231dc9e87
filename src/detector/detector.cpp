// SPDX-License-Identifier: MIT
// Detector: the method's flow, colour candidates -> depth verification -> detections.
#include "cuboid/detector.h"

#include <algorithm>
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
    unconfirmed_.init(static_cast<std::size_t>(config_.capacities.maxCandidates));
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
      unconfirmed_.clear();
      for (std::size_t i = 0; i < candidates.size(); ++i) {
        if (verify(candidates[i].classId, candidates[i].roi, frame)) continue;
        unconfirmed_.push(Unconfirmed{&candidates[i], geometry_.lastRoiHadUndersizedTop()});
      }
      joinCandidates(frame);
      for (const Unconfirmed& u : unconfirmed_) {
        if (u.candidate != nullptr) addRegion(u.candidate->classId, u.candidate->bbox);
      }
    }
    stats_.stageMs[static_cast<int>(Stage::Geometry)] = msSince(t1);
    return finish(frame, t0);
  }

private:
  // Verifies the colour box `roi` of class `classId` in depth; true when it confirmed tops.
  bool verify(int classId, const int roi[4], const Frame& frame) {
    RoiRequest req;
    req.classId = classId;
    for (int i = 0; i < 4; ++i) req.colorRoi[i] = roi[i];
    req.classMap = color_.classMap();
    roiTops_.clear();
    const RoiOutcome outcome = geometry_.verify(req, frame.depth, roiTops_, stats_);
    if (outcome != RoiOutcome::Confirmed || roiTops_.empty()) return false;
    for (const Detection& d : roiTops_) mergeDetection(d);
    return true;
  }

  // Step 2b: a plate across a top's whole width in another colour (a white magnet plate,
  // ../shared/BRICKS.md) cuts the top's colour region in two, and each half's box holds
  // only half a top. Two unconfirmed candidates of one class, each of whose boxes held a
  // top-height cluster with a side shorter than the brick's or cut by the box's border
  // (GeometryStage::lastRoiHadUndersizedTop), and whose boxes are at most the smaller
  // box's longer side apart, are verified once more as one box (the geometry then rejoins
  // the halves, GeometryStage step 10f). Each candidate leads at most one such attempt,
  // with the first near partner after it, so a frame costs at most one extra verification
  // per candidate; a confirmed pair is no longer a region.
  void joinCandidates(const Frame& frame) {
    const std::size_t n = unconfirmed_.size();
    for (std::size_t a = 0; a < n; ++a) {
      Unconfirmed& ua = unconfirmed_[a];
      if (ua.candidate == nullptr || !ua.piece) continue;
      const Candidate& ca = *ua.candidate;
      for (std::size_t b = a + 1; b < n; ++b) {
        Unconfirmed& ub = unconfirmed_[b];
        if (ub.candidate == nullptr || !ub.piece) continue;
        const Candidate& cb = *ub.candidate;
        if (cb.classId != ca.classId || !boxesNear(ca.bbox, cb.bbox)) continue;
        const int roi[4] = {std::min(ca.roi[0], cb.roi[0]), std::min(ca.roi[1], cb.roi[1]),
                            std::max(ca.roi[2], cb.roi[2]), std::max(ca.roi[3], cb.roi[3])};
        stats_.add(Counter::JoinedCandidates);
        if (verify(ca.classId, roi, frame)) ua.candidate = ub.candidate = nullptr;
        break;
      }
    }
  }

  // The gap between two boxes (pixels, 0 when they overlap) is at most the smaller box's
  // longer side (a plate is shorter than the pieces of a top are wide).
  static bool boxesNear(const int a[4], const int b[4]) {
    const int gx = std::max(0, std::max(a[0] - b[2], b[0] - a[2]) - 1);
    const int gy = std::max(0, std::max(a[1] - b[3], b[1] - a[3]) - 1);
    const auto longer = [](const int r[4]) { return std::max(r[2] - r[0] + 1, r[3] - r[1] + 1); };
    const auto areaOf = [](const int r[4]) { return (r[2] - r[0] + 1) * (r[3] - r[1] + 1); };
    const int reach = areaOf(a) < areaOf(b) ? longer(a) : longer(b);
    return gx <= reach && gy <= reach;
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
  // A candidate not confirmed (nullptr once joined and confirmed), and whether its box held
  // an undersized or cut top (GeometryStage::lastRoiHadUndersizedTop).
  struct Unconfirmed {
    const Candidate* candidate;
    bool piece;
  };
  FixedVector<Unconfirmed> unconfirmed_;
};

}  // namespace

Result<std::unique_ptr<Detector>> Detector::create(const Config& config, const CameraCalibration& calib) {
  return detail::makeDetector<DetectorImpl>(config, calib);
}

}  // namespace cuboid
