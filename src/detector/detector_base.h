// SPDX-License-Identifier: MIT
// Internal: the frame bookkeeping every Detector implementation shares (full and ablations).
#pragma once

#include <chrono>
#include <memory>
#include <vector>

#include "core/fixed_vector.h"
#include "cuboid/camera.h"
#include "cuboid/config.h"
#include "cuboid/detection.h"
#include "cuboid/detector.h"
#include "cuboid/frame.h"
#include "cuboid/status.h"

namespace cuboid::detail {

/// What the full detector and both ablations (detector/ablations.h) have in common: the
/// validated Config and calibration, the class-name table, the output tables (detections
/// and regions, sized from Config::capacities), the frame-size check and the assembly of
/// the FrameResult (total time, spans, stats). A subclass implements process() as
///
///   const auto t0 = Clock::now();
///   if (!beginFrame(frame)) return finish(frame, t0);   // BadFrameSize already counted
///   ... stages, addDetection() / addRegion() ...
///   return finish(frame, t0);
///
/// Memory: initBase() sizes every table; nothing here allocates after it. Ownership: the
/// spans in the FrameResult view this object's tables and stay valid until the next
/// beginFrame(). Not thread-safe (one frame at a time, like Detector).
class DetectorBase : public Detector {
public:
  using Clock = std::chrono::steady_clock;

  const Config& config() const override { return config_; }
  const CameraCalibration& calibration() const override { return calib_; }
  Span<const char* const> classNames() const override;

protected:
  /// Validates config and calibration (errors name the key or field: Errc::InvalidArgument
  /// or Errc::OutOfRange as Config::validate / validateCalibration return them), keeps
  /// copies and sizes the output tables. Call first in the subclass's init().
  Status initBase(const Config& config, const CameraCalibration& calib);

  /// Starts a frame: clears stats and output tables. Returns false, with
  /// Counter::BadFrameSize counted, when the frame's images are missing or do not have the
  /// calibration's sizes (such a frame cannot be mapped between the two images).
  bool beginFrame(const Frame& frame);

  /// Appends to the output tables; when one is full its counter (DroppedDetections,
  /// DroppedOutputRegions) goes up and the value is dropped. bbox: colour pixels
  /// {x0, y0, x1, y1}, inclusive.
  void addDetection(const Detection& d);
  void addRegion(int classId, const int bbox[4]);

  /// The frame's result: total time since t0 (also stored as Stage::Total), the output
  /// tables as spans and a copy of the stats.
  FrameResult finish(const Frame& frame, Clock::time_point t0);

  /// Milliseconds from t0 to now (steady clock), for the per-stage times.
  static double msSince(Clock::time_point t0);

  Config config_;
  CameraCalibration calib_;
  FixedVector<Detection> detections_;
  FixedVector<Region> regions_;
  FrameStats stats_;

private:
  bool sizesMatch(const Frame& f) const;

  std::vector<const char*> names_;  // views config_.classes[i].name
};

/// Creates a T (a DetectorBase subclass with `Status init(const Config&, const
/// CameraCalibration&)`) and initialises it; init()'s error is returned as it is.
template <typename T>
Result<std::unique_ptr<Detector>> makeDetector(const Config& config, const CameraCalibration& calib) {
  auto d = std::make_unique<T>();
  Status s = d->init(config, calib);
  if (!s.isOk()) return s;
  return std::unique_ptr<Detector>(std::move(d));
}

}  // namespace cuboid::detail
