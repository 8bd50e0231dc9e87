// SPDX-License-Identifier: MIT
// Detector: the method's flow, colour candidates -> depth verification -> detections.
#include "cuboid/detector.h"

#include <chrono>
#include <cmath>
#include <vector>

#include "color/color_stage.h"
#include "core/fixed_vector.h"
#include "geometry/geometry_stage.h"

namespace cuboid {
namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

class DetectorImpl final : public Detector {
public:
  Status init(const Config& config, const CameraCalibration& calib) {
    CUBOID_TRY(config.validate());
    CUBOID_TRY(validateCalibration(calib));
    config_ = config;
    calib_ = calib;
    CUBOID_TRY(color_.configure(config_, calib_.color.width, calib_.color.height));
    CUBOID_TRY(geometry_.configure(config_, calib_));
    detections_.init(static_cast<std::size_t>(config_.capacities.maxDetections));
    regions_.init(static_cast<std::size_t>(config_.capacities.maxRegions));
    roiTops_.init(static_cast<std::size_t>(config_.capacities.maxClusters));
    names_.clear();
    for (const BrickClass& k : config_.classes) names_.push_back(k.name.c_str());
    return Status::ok();
  }

  FrameResult process(const Frame& frame) override {
    const auto t0 = std::chrono::steady_clock::now();
    stats_.reset();
    detections_.clear();
    regions_.clear();

    // Step 0: a frame that does not match the calibration cannot be mapped between the
    // two images; say so in the stats instead of guessing.
    if (!sizesMatch(frame)) {
      stats_.add(Counter::BadFrameSize);
      return finish(frame, t0);
    }

    // Step 1: colour candidates (labelling, components, contours, area, voting).
    const Span<const Candidate> candidates = color_.process(frame, stats_);
    stats_.stageMs[static_cast<int>(Stage::Color)] = msSince(t0);

    // Step 2: each candidate's enlarged box in depth. The frame's ground plane is only
    // estimated when some candidate needs it, so empty frames stay cheap.
    const auto t1 = std::chrono::steady_clock::now();
    if (!candidates.empty()) {
      geometry_.beginFrame(frame.depth, stats_);
      for (const Candidate& c : candidates) verifyCandidate(c, frame);
    }
    stats_.stageMs[static_cast<int>(Stage::Geometry)] = msSince(t1);
    return finish(frame, t0);
  }

  const Config& config() const override { return config_; }
  const CameraCalibration& calibration() const override { return calib_; }
  Span<const char* const> classNames() const override { return Span<const char* const>(names_.data(), names_.size()); }

private:
  bool sizesMatch(const Frame& f) const {
    if (f.depth.width != calib_.depth.width || f.depth.height != calib_.depth.height || f.depth.data == nullptr)
      return false;
    if (f.colorFormat == ColorFormat::Rgb8)
      return f.rgb.data != nullptr && f.rgb.width == calib_.color.width && f.rgb.height == calib_.color.height;
    return f.yuyv.data != nullptr && f.yuyv.width == calib_.color.width && f.yuyv.height == calib_.color.height;
  }

  void verifyCandidate(const Candidate& c, const Frame& frame) {
    RoiRequest req;
    req.classId = c.classId;
    for (int i = 0; i < 4; ++i) req.colorRoi[i] = c.roi[i];
    req.classMap = color_.classMap();
    roiTops_.clear();
    const RoiOutcome outcome = geometry_.verify(req, frame.depth, roiTops_, stats_);
    if (outcome == RoiOutcome::Confirmed && !roiTops_.empty()) {
      for (const Detection& d : roiTops_) addDetection(d);
      return;
    }
    Region r;
    r.classId = c.classId;
    for (int i = 0; i < 4; ++i) r.bbox[i] = c.bbox[i];
    if (!regions_.push(r)) stats_.add(Counter::DroppedOutputRegions);
  }

  // Two candidates (e.g. a brick split by its magnet plate) can confirm the same top: keep
  // the better-scored one when centres are closer than half the brick's width.
  void addDetection(const Detection& d) {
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
    if (!detections_.push(d)) stats_.add(Counter::DroppedDetections);
  }

  FrameResult finish(const Frame& frame, std::chrono::steady_clock::time_point t0) {
    FrameResult r;
    r.frame = frame.number;
    r.ms = msSince(t0);
    stats_.stageMs[static_cast<int>(Stage::Total)] = r.ms;
    r.detections = detections_.span();
    r.regions = regions_.span();
    r.stats = stats_;
    return r;
  }

  Config config_;
  CameraCalibration calib_;
  ColorStage color_;
  GeometryStage geometry_;
  FixedVector<Detection> detections_;
  FixedVector<Region> regions_;
  FixedVector<Detection> roiTops_;
  FrameStats stats_;
  std::vector<const char*> names_;
};

}  // namespace

Result<std::unique_ptr<Detector>> Detector::create(const Config& config, const CameraCalibration& calib) {
  auto d = std::make_unique<DetectorImpl>();
  Status s = d->init(config, calib);
  if (!s.isOk()) return s;
  return std::unique_ptr<Detector>(std::move(d));
}

}  // namespace cuboid
