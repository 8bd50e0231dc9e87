// SPDX-License-Identifier: MIT
// Internal: the frame bookkeeping shared by the detector and its ablations.
#include "detector/detector_base.h"

namespace cuboid::detail {

Span<const char* const> DetectorBase::classNames() const {
  return Span<const char* const>(names_.data(), names_.size());
}

Status DetectorBase::initBase(const Config& config, const CameraCalibration& calib) {
  // Step 1: validation first, so a bad key or field is named before anything is sized.
  CUBOID_TRY(config.validate());
  CUBOID_TRY(validateCalibration(calib));
  config_ = config;
  calib_ = calib;
  // Step 2: the output tables, sized once from the capacities so process() never allocates.
  detections_.init(static_cast<std::size_t>(config_.capacities.maxDetections));
  regions_.init(static_cast<std::size_t>(config_.capacities.maxRegions));
  // The names point into config_ (owned here), so they live as long as this object.
  names_.clear();
  for (const BrickClass& k : config_.classes) names_.push_back(k.name.c_str());
  return Status::ok();
}

bool DetectorBase::beginFrame(const Frame& frame) {
  stats_.reset();
  detections_.clear();
  regions_.clear();
  // A frame that does not match the calibration cannot be mapped between the two images;
  // say so in the stats instead of guessing.
  if (!sizesMatch(frame)) {
    stats_.add(Counter::BadFrameSize);
    return false;
  }
  return true;
}

bool DetectorBase::sizesMatch(const Frame& f) const {
  if (f.depth.width != calib_.depth.width || f.depth.height != calib_.depth.height || f.depth.data == nullptr)
    return false;
  if (f.colorFormat == ColorFormat::Rgb8)
    return f.rgb.data != nullptr && f.rgb.width == calib_.color.width && f.rgb.height == calib_.color.height;
  return f.yuyv.data != nullptr && f.yuyv.width == calib_.color.width && f.yuyv.height == calib_.color.height;
}

void DetectorBase::addDetection(const Detection& d) {
  // Full table: the counter goes up and the frame goes on (STYLE.md, error model).
  if (!detections_.push(d)) stats_.add(Counter::DroppedDetections);
}

void DetectorBase::addRegion(int classId, const int bbox[4]) {
  Region r;
  r.classId = classId;
  for (int i = 0; i < 4; ++i) r.bbox[i] = bbox[i];
  if (!regions_.push(r)) stats_.add(Counter::DroppedOutputRegions);
}

FrameResult DetectorBase::finish(const Frame& frame, Clock::time_point t0) {
  FrameResult r;
  r.frame = frame.number;
  r.ms = msSince(t0);
  stats_.stageMs[static_cast<int>(Stage::Total)] = r.ms;
  r.detections = detections_.span();
  r.regions = regions_.span();
  r.stats = stats_;
  return r;
}

double DetectorBase::msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace cuboid::detail
