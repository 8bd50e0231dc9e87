// SPDX-License-Identifier: MIT
// Ablations: the detector with one half of the method removed, to show what each half buys.
#include "detector/ablations.h"

#include <cmath>

#include "color/class_table.h"
#include "color/color_stage.h"
#include "core/fixed_vector.h"
#include "detector/detector_base.h"
#include "geometry/geometry_stage.h"

namespace cuboid {
namespace {

// What both ablations share with the full detector (validation, output tables, frame-size
// check and the result assembly) is detail::DetectorBase; only process() differs.

// ---------------------------------------------------------------------------------------
// Colour only: what the colour stage alone would report. It shows the false positives that
// geometric verification removes (flat plates, grass, brick-coloured objects) and how far
// the region's rectangle centre is from the true top centre.
class ColorOnlyDetector final : public detail::DetectorBase {
public:
  Status init(const Config& config, const CameraCalibration& calib) {
    CUBOID_TRY(initBase(config, calib));
    CUBOID_TRY(color_.configure(config_, calib_.color.width, calib_.color.height));
    CUBOID_TRY(geometry_.configure(config_, calib_));
    // The colour camera's centre and axes in the depth frame, for the pixel rays.
    colorToDepth_ = invert(calib_.depthToColor);
    return Status::ok();
  }

  FrameResult process(const Frame& frame) override {
    const auto t0 = Clock::now();
    // Step 0: a frame without the calibration's sizes is empty, BadFrameSize says so.
    if (!beginFrame(frame)) return finish(frame, t0);
    // Step 1: the same colour candidates as the full detector.
    const Span<const Candidate> candidates = color_.process(frame, stats_);
    stats_.stageMs[static_cast<int>(Stage::Color)] = msSince(t0);
    if (candidates.empty()) return finish(frame, t0);

    // Step 2: the frame's ground plane is the only depth the ablation may use: it places
    // the top face at class height without checking that anything stands there.
    const auto t1 = Clock::now();
    geometry_.beginFrame(frame.depth, stats_);
    const Plane* ground = geometry_.frameGround();
    for (const Candidate& c : candidates) {
      Detection d;
      if (ground == nullptr || !placeOnGround(c, *ground, &d)) {
        if (ground == nullptr) stats_.add(Counter::NoGround);
        addRegion(c.classId, c.bbox);
        continue;
      }
      addDetection(d);
    }
    stats_.stageMs[static_cast<int>(Stage::Geometry)] = msSince(t1);
    return finish(frame, t0);
  }

private:
  // Step 2a: ray through the rectangle centre, from the colour camera's centre, intersected
  // with n.p + d = h (the ground raised by the class height; n points at the camera).
  bool placeOnGround(const Candidate& c, const Plane& ground, Detection* out) const {
    const BrickClass& k = config_.classes[static_cast<std::size_t>(c.classId)];
    const Eigen::Vector3f dirColor = deprojectPixel(calib_.color, c.rect.cx, c.rect.cy, 1.0f);
    const Eigen::Vector3f origin = transformPoint(colorToDepth_, Eigen::Vector3f::Zero());
    const Eigen::Vector3f dir = transformPoint(colorToDepth_, dirColor) - origin;
    const Eigen::Vector3f n(ground.n[0], ground.n[1], ground.n[2]);
    const float denom = n.dot(dir);
    if (!(std::fabs(denom) > 1e-6f)) return false;
    const float t = (k.heightM - ground.d - n.dot(origin)) / denom;
    if (!(t > 0) || !std::isfinite(t)) return false;
    const Eigen::Vector3f p = origin + t * dir;
    if (!(p.z() > 0)) return false;
    Detection d;
    d.classId = c.classId;
    d.centerM[0] = p.x();
    d.centerM[1] = p.y();
    d.centerM[2] = p.z();
    d.pixel[0] = c.rect.cx;
    d.pixel[1] = c.rect.cy;
    const float mPerPx = p.z() / static_cast<float>(calib_.color.fx);
    d.sizeM[0] = c.rect.lengthPx * mPerPx;
    d.sizeM[1] = c.rect.widthPx * mPerPx;
    d.yawRad = 0;
    d.heightM = k.heightM;
    d.score = 0.5f;
    *out = d;
    return true;
  }

  ColorStage color_;
  GeometryStage geometry_;
  Extrinsics colorToDepth_;
};

// ---------------------------------------------------------------------------------------
// Depth only: what the geometry alone would find when it must search the whole frame. It
// shows what colour buys: speed (small ROIs instead of the frame) and recall at range
// (a dense sample of a small box instead of a coarse sample of everything).
class DepthOnlyDetector final : public detail::DetectorBase {
public:
  Status init(const Config& config, const CameraCalibration& calib) {
    CUBOID_TRY(initBase(config, calib));
    // The whole frame is one ROI; let it hold as many points as the ROI capacity allows,
    // else the stride rule would sample it as coarsely as one small candidate box.
    Config whole = config_;
    whole.geometry.roiTargetPoints = whole.capacities.maxRoiPoints;
    CUBOID_TRY(geometry_.configure(whole, calib_));
    CUBOID_TRY(table_.configure(config_.classes));
    classMap_.allocate(calib_.color.width, calib_.color.height);
    tops_.init(static_cast<std::size_t>(config_.capacities.maxClusters));
    return Status::ok();
  }

  FrameResult process(const Frame& frame) override {
    const auto t0 = Clock::now();
    // Step 0: a frame without the calibration's sizes is empty, BadFrameSize says so.
    if (!beginFrame(frame)) return finish(frame, t0);
    // Step 1: the frame ground and, per class, planes + clusters + the brick-top test over
    // the whole image (no colour involved: the class only sets the expected size).
    geometry_.beginFrame(frame.depth, stats_);
    RoiRequest req;
    req.colorRoi[0] = 0;
    req.colorRoi[1] = 0;
    req.colorRoi[2] = calib_.color.width - 1;
    req.colorRoi[3] = calib_.color.height - 1;
    const auto tGeo = Clock::now();
    bool labelled = false;
    for (int k = 0; k < static_cast<int>(config_.classes.size()); ++k) {
      req.classId = k;
      tops_.clear();
      if (geometry_.verify(req, frame.depth, tops_, stats_) != RoiOutcome::Confirmed) continue;
      // Step 2: colour read afterwards, only for frames where geometry found a top.
      if (!labelled) {
        labelColors(frame);
        labelled = true;
      }
      for (const Detection& d : tops_) {
        if (colorAgrees(d)) addDetection(d);
      }
    }
    stats_.stageMs[static_cast<int>(Stage::Geometry)] = msSince(tGeo);
    return finish(frame, t0);
  }

private:
  // Step 2 (before 2a): the class of every colour pixel, by the exact HSV table the colour
  // stage uses, only for frames where geometry found something to read it for.
  void labelColors(const Frame& frame) {
    bool ok = false;
    if (frame.colorFormat == ColorFormat::Rgb8) {
      table_.labelImage(frame.rgb, classMap_.view());
      ok = true;
    } else {
      ok = table_.labelYuyvImage(frame.yuyv, classMap_.view());
    }
    if (!ok) {
      for (int y = 0; y < classMap_.height(); ++y)
        for (int x = 0; x < classMap_.width(); ++x) classMap_.view().at(x, y) = 0;
    }
  }

  // Step 2a: a window of half the top's width around its projected centre; the top keeps
  // its class when that class has the most labelled pixels there and covers at least 30%
  // of the window (a magnet plate of another shade leaves part of it unlabelled).
  bool colorAgrees(const Detection& d) const {
    if (!(d.centerM[2] > 0) || !std::isfinite(d.pixel[0]) || !std::isfinite(d.pixel[1])) return false;
    const BrickClass& k = config_.classes[static_cast<std::size_t>(d.classId)];
    const float halfPx = 0.5f * k.widthM * static_cast<float>(calib_.color.fx) / d.centerM[2];
    const int r = static_cast<int>(std::ceil(halfPx)) > 1 ? static_cast<int>(std::ceil(halfPx)) : 1;
    const int cu = static_cast<int>(std::lround(d.pixel[0])), cv = static_cast<int>(std::lround(d.pixel[1]));
    std::uint32_t counts[256] = {};
    std::uint32_t total = 0;
    const ImageView<const std::uint8_t> map = classMap_.view().asConst();
    for (int y = cv - r; y <= cv + r; ++y) {
      for (int x = cu - r; x <= cu + r; ++x) {
        if (!map.contains(x, y)) continue;
        ++counts[map.at(x, y)];
        ++total;
      }
    }
    const auto want = static_cast<std::size_t>(d.classId + 1);
    if (total == 0 || 10u * counts[want] < 3u * total) return false;
    for (std::size_t c = 1; c < 256; ++c) {
      if (c != want && counts[c] > counts[want]) return false;
    }
    return true;
  }

  GeometryStage geometry_;
  ClassTable table_;
  Image<std::uint8_t> classMap_;
  FixedVector<Detection> tops_;
};

}  // namespace

Result<std::unique_ptr<Detector>> createColorOnlyDetector(const Config& config, const CameraCalibration& calib) {
  return detail::makeDetector<ColorOnlyDetector>(config, calib);
}

Result<std::unique_ptr<Detector>> createDepthOnlyDetector(const Config& config, const CameraCalibration& calib) {
  return detail::makeDetector<DepthOnlyDetector>(config, calib);
}

}  // namespace cuboid
