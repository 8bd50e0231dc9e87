// SPDX-License-Identifier: MIT
// cuboid_peers: the detector's fused method re-implemented with OpenCV + PCL (issue 8's reference).
//
// Same method and the SAME thresholds as src/ (read from cuboid::Config), written the way a
// competent OpenCV/PCL user would write it: cvtColor(RGB2HSV) + inRange masks, findContours,
// approxPolyDP, minAreaRect, region voting on masks; per candidate a pcl::PointCloud from
// the depth box (same calibration and extrinsics), repeated pcl::SACSegmentation planes,
// pcl::EuclideanClusterExtraction, pcl::ConvexHull area, the same brick-top test. It prints
// our JSON Lines (io::formatDetectionLine) with "ms" = processing time of the frame
// (decoding the files is not timed, as in `cuboid detect`).
//
// Differences that the libraries impose, on purpose kept small:
//  - PCL's RANSAC and clustering take ONE distance per call, so the depth-dependent inlier
//    distance and cluster tolerance of src/geometry are evaluated at the ROI's mean depth;
//  - region area is the contour's pixel count estimated from contourArea + half the
//    perimeter + 1 (contourArea runs through pixel centres, our minAreaPx counts pixels);
//  - RANSAC draws from PCL's own generator (fixed seed), not our splitmix64.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/common/centroid.h>
#include <pcl/common/common.h>
#include <pcl/common/eigen.h>
#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/convex_hull.h>

#include <algorithm>
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "cuboid/camera.h"
#include "cuboid/config.h"
#include "cuboid/detection.h"
#include "drivers/replay_source.h"
#include "io/config_json.h"
#include "io/detection_jsonl.h"
#include "platform/sys.h"

namespace {

using cuboid::Config;
using cuboid::Counter;
using cuboid::Detection;
using cuboid::FrameStats;
using cuboid::Region;

constexpr int kNoDepth = -1;
constexpr int kOutside = -2;

// n.p + d = 0 with |n| = 1 and d >= 0 (normal towards the camera), as src/geometry's
// Plane, so dist() is the height above the plane on the camera's side.
struct Plane {
  Eigen::Vector3f n{0, 0, 1};
  float d = 0;
  float dist(const pcl::PointXYZ& p) const { return n.x() * p.x + n.y() * p.y + n.z() * p.z + d; }
};

// One colour region that passed the filters: what region voting and the depth half need.
struct Candidate {
  int classId = -1;
  double areaPx = 0;
  int order = 0;  // tie-break: discovery order
  int bbox[4] = {0, 0, 0, 0};
  int roi[4] = {0, 0, 0, 0};
  cv::RotatedRect rect;
  std::vector<cv::Point> contour;
};

float clamp01(float v) { return v < 0 ? 0 : (v > 1 ? 1 : v); }

// The whole method for one calibration and configuration. Unlike src/ it allocates freely
// (cv::Mat, pcl::PointCloud, std::vector per frame), as typical OpenCV/PCL code does;
// buffers that are reused across frames are members only where that is the idiom.
class PeerDetector {
public:
  PeerDetector(const Config& config, const cuboid::CameraCalibration& calib)
      : cfg_(config), g_(config.geometry), calib_(calib), colorToDepth_(cuboid::invert(calib.depthToColor)) {
    for (const cuboid::BrickClass& k : cfg_.classes) names_.push_back(k.name.c_str());
  }

  cuboid::Span<const char* const> classNames() const { return {names_.data(), names_.size()}; }

  // One frame -> detections_ / regions_ / stats_.
  void process(const cuboid::Frame& frame) {
    detections_.clear();
    regions_.clear();
    stats_.reset();
    frameGroundDone_ = false;
    frameGroundValid_ = false;
    // The depth image as a cv::Mat view for cheap row access (no copy).
    depth_ = cv::Mat(frame.depth.height, frame.depth.width, CV_16UC1,
                     const_cast<std::uint16_t*>(frame.depth.data), frame.depth.strideBytes);
    const std::vector<Candidate> candidates = colorCandidates(frame);
    for (const Candidate& c : candidates) verify(c);
  }

  std::vector<Detection> detections_;
  std::vector<Region> regions_;
  FrameStats stats_;

private:
  // ---------------------------------------------------------------- colour half
  std::vector<Candidate> colorCandidates(const cuboid::Frame& frame) {
    // Step 1: HSV (OpenCV's 8-bit scale H 0..180, the scale of Config's HsvBox) and one
    // mask per class; where classes overlap the class listed first wins, as in ClassTable.
    const cv::Mat rgb(frame.rgb.height, frame.rgb.width, CV_8UC3, const_cast<cuboid::Rgb8*>(frame.rgb.data),
                      frame.rgb.strideBytes);
    cv::cvtColor(rgb, hsv_, cv::COLOR_RGB2HSV);
    labels_.create(rgb.rows, rgb.cols, CV_8UC1);
    labels_.setTo(0);
    taken_ = cv::Mat::zeros(rgb.rows, rgb.cols, CV_8UC1);
    std::vector<Candidate> all;
    int order = 0;
    for (std::size_t k = 0; k < cfg_.classes.size(); ++k) {
      mask_ = cv::Mat::zeros(rgb.rows, rgb.cols, CV_8UC1);
      for (const cuboid::HsvBox& b : cfg_.classes[k].hsv) {
        if (b.hMin <= b.hMax) {
          cv::inRange(hsv_, cv::Scalar(b.hMin, b.sMin, b.vMin), cv::Scalar(b.hMax, b.sMax, b.vMax), tmp_);
          mask_ |= tmp_;
        } else {  // hue wraps (red): [hMin, 180] and [0, hMax]
          cv::inRange(hsv_, cv::Scalar(b.hMin, b.sMin, b.vMin), cv::Scalar(180, b.sMax, b.vMax), tmp_);
          mask_ |= tmp_;
          cv::inRange(hsv_, cv::Scalar(0, b.sMin, b.vMin), cv::Scalar(b.hMax, b.sMax, b.vMax), tmp_);
          mask_ |= tmp_;
        }
      }
      cv::bitwise_and(mask_, ~taken_, mask_);
      taken_ |= mask_;
      labels_.setTo(static_cast<int>(k + 1), mask_);

      // Step 2: outer contours (8-connected, like our components), area, polygon, rectangle.
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(mask_, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
      // A contour's region measures: area (pixels, as our components count them), rectangle.
      auto measure = [](const std::vector<cv::Point>& c, double* area, cv::RotatedRect* rect) {
        *area = cv::contourArea(c) + 0.5 * cv::arcLength(c, true) + 1.0;
        // minAreaRect runs through pixel centres; +1 a side covers the pixel squares.
        *rect = cv::minAreaRect(c);
        rect->size.width += 1.0f;
        rect->size.height += 1.0f;
      };
      auto ragged = [this](const std::vector<cv::Point>& c, double area, const cv::RotatedRect& rect) {
        std::vector<cv::Point> poly;
        cv::approxPolyDP(c, poly, static_cast<double>(cfg_.color.polygonEpsilonPx), true);
        // Too many vertices is texture unless the region fills its rectangle (our step 3b').
        return static_cast<int>(poly.size()) > cfg_.color.maxPolygonVertices &&
               !(area >= static_cast<double>(cfg_.color.raggedMinFill) * static_cast<double>(rect.size.area()));
      };
      auto add = [&](std::vector<cv::Point>& c, double area, const cv::RotatedRect& rect) {
        Candidate cand;
        cand.classId = static_cast<int>(k);
        cand.areaPx = area;
        cand.order = order++;
        cand.rect = rect;
        const cv::Rect br = cv::boundingRect(c);
        cand.bbox[0] = br.x;
        cand.bbox[1] = br.y;
        cand.bbox[2] = br.x + br.width - 1;
        cand.bbox[3] = br.y + br.height - 1;
        const int gx = std::max(cfg_.color.roiMarginPx, static_cast<int>(std::ceil(cfg_.color.roiEnlarge * static_cast<float>(br.width))));
        const int gy = std::max(cfg_.color.roiMarginPx, static_cast<int>(std::ceil(cfg_.color.roiEnlarge * static_cast<float>(br.height))));
        cand.roi[0] = std::max(0, cand.bbox[0] - gx);
        cand.roi[1] = std::max(0, cand.bbox[1] - gy);
        cand.roi[2] = std::min(rgb.cols - 1, cand.bbox[2] + gx);
        cand.roi[3] = std::min(rgb.rows - 1, cand.bbox[3] + gy);
        cand.contour = std::move(c);
        all.push_back(std::move(cand));
      };
      for (std::vector<cv::Point>& c : contours) {
        double area = 0;
        cv::RotatedRect rect;
        measure(c, &area, &rect);
        if (area < cfg_.color.minAreaPx) {
          stats_.add(Counter::SmallRegions);
          continue;
        }
        if (!ragged(c, area, rect)) {
          add(c, area, rect);
          continue;
        }
        stats_.add(Counter::TexturedRegions);
        // Our step 3e: the textured region's mask opened with a 3x3 square; its solid parts
        // that fill 0.72 of their rectangle are candidates, and its specks leave the labels.
        const cv::Rect br = cv::boundingRect(c);
        cv::Mat region = cv::Mat::zeros(br.height, br.width, CV_8UC1);
        const std::vector<std::vector<cv::Point>> one{c};
        cv::drawContours(region, one, 0, cv::Scalar(255), cv::FILLED, cv::LINE_8, cv::noArray(), INT_MAX,
                         cv::Point(-br.x, -br.y));
        cv::bitwise_and(region, mask_(br), region);
        cv::Mat opened;
        cv::morphologyEx(region, opened, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)),
                         cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
        stats_.add(Counter::OpenedRegions);
        cv::Mat specks = region & ~opened;
        labels_(br).setTo(0, specks);
        std::vector<std::vector<cv::Point>> parts;
        cv::findContours(opened, parts, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, br.tl());
        for (std::vector<cv::Point>& q : parts) {
          double qa = 0;
          cv::RotatedRect qr;
          measure(q, &qa, &qr);
          if (qa < cfg_.color.minAreaPx || ragged(q, qa, qr) || qa < 0.72 * static_cast<double>(qr.size.area())) continue;
          add(q, qa, qr);
        }
      }
    }
    stats_.add(Counter::Candidates, static_cast<std::uint32_t>(all.size()));

    // Step 3: region voting, largest first, by the rules of ColorStage (color_stage.h):
    // every kept candidate votes with its tight rotated rectangle; on a candidate of
    // another class only when that candidate's box lies wholly inside its box (a fragment);
    // a kept candidate spanning the frame (a quarter of it, or three borders) never votes.
    std::sort(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) {
      return a.areaPx != b.areaPx ? a.areaPx > b.areaPx : a.order < b.order;
    });
    auto spansFrame = [&rgb](const Candidate& k) {
      const int borders = (k.bbox[0] == 0) + (k.bbox[1] == 0) + (k.bbox[2] == rgb.cols - 1) + (k.bbox[3] == rgb.rows - 1);
      return borders >= 3 || k.areaPx * 4 > static_cast<double>(rgb.cols) * rgb.rows;
    };
    std::vector<Candidate> kept;
    for (Candidate& c : all) {
      const cv::Rect br(c.bbox[0], c.bbox[1], c.bbox[2] - c.bbox[0] + 1, c.bbox[3] - c.bbox[1] + 1);
      cv::Mat cover = cv::Mat::zeros(br.height, br.width, CV_8UC1);
      bool any = false;
      for (const Candidate& k : kept) {
        if (spansFrame(k)) continue;
        if (k.classId != c.classId &&
            (c.bbox[0] < k.bbox[0] || c.bbox[1] < k.bbox[1] || c.bbox[2] > k.bbox[2] || c.bbox[3] > k.bbox[3]))
          continue;
        if ((br & cv::Rect(k.bbox[0], k.bbox[1], k.bbox[2] - k.bbox[0] + 1, k.bbox[3] - k.bbox[1] + 1)).empty()) continue;
        cv::Point2f corners[4];
        k.rect.points(corners);
        std::vector<cv::Point> quad;
        for (const cv::Point2f& q : corners) quad.emplace_back(cvRound(q.x) - br.x, cvRound(q.y) - br.y);
        cv::fillConvexPoly(cover, quad, cv::Scalar(255));
        any = true;
      }
      if (any) {
        cv::Mat own = cv::Mat::zeros(br.height, br.width, CV_8UC1);
        const std::vector<std::vector<cv::Point>> one{c.contour};
        cv::drawContours(own, one, 0, cv::Scalar(255), cv::FILLED, cv::LINE_8, cv::noArray(), INT_MAX,
                         cv::Point(-br.x, -br.y));
        cv::compare(labels_(br), c.classId + 1, classMask_, cv::CMP_EQ);
        cv::bitwise_and(own, classMask_, own);  // the region's own pixels (not its holes)
        const int ownPx = cv::countNonZero(own);
        cv::bitwise_and(own, cover, cover);
        const int covered = cv::countNonZero(cover);
        if (static_cast<double>(covered) > static_cast<double>(cfg_.color.voteMaxOverlap) * ownPx) {
          stats_.add(Counter::VotedOut);
          continue;
        }
      }
      if (static_cast<int>(kept.size()) >= cfg_.capacities.maxCandidates) {
        stats_.add(Counter::DroppedRegions);
        continue;
      }
      kept.push_back(std::move(c));
    }
    return kept;
  }

  // ---------------------------------------------------------------- depth half
  // Depth noise RMS at z and the RANSAC inlier distance there (src/geometry's InlierModel).
  float sigmaAt(float z) const { return g_.noiseRmsAt1mM * z * z; }
  float inlierAt(float z) const { return std::min(g_.planeDistanceM + g_.noiseSigmas * sigmaAt(z), g_.maxPlaneDistanceM); }

  // Depth pixel -> point in the depth frame; point -> colour pixel. The same calibration
  // maths (camera.h) as src/, so both sides see identical points.
  pcl::PointXYZ deproject(int u, int v, std::uint16_t raw) const {
    const auto z = static_cast<float>(static_cast<double>(raw) * calib_.depthScaleM);
    const Eigen::Vector3f p = cuboid::deprojectPixel(calib_.depth, static_cast<float>(u), static_cast<float>(v), z);
    return pcl::PointXYZ(p.x(), p.y(), p.z());
  }
  cv::Point2f toColor(const pcl::PointXYZ& p) const {
    const Eigen::Vector2f px =
        cuboid::projectPoint(calib_.color, cuboid::transformPoint(calib_.depthToColor, Eigen::Vector3f(p.x, p.y, p.z)));
    return {px.x(), px.y()};
  }

  // SACSegmentation of one plane among `indices`; false when too small.
  bool segmentPlane(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, const pcl::IndicesPtr& indices, float threshold,
                    Plane* plane, pcl::PointIndices* inliers) {
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setOptimizeCoefficients(true);
    seg.setModelType(pcl::SACMODEL_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setDistanceThreshold(static_cast<double>(threshold));
    seg.setMaxIterations(g_.ransacMaxIterations);
    seg.setProbability(static_cast<double>(g_.ransacConfidence));
    seg.setInputCloud(cloud);
    seg.setIndices(indices);
    pcl::ModelCoefficients coef;
    seg.segment(*inliers, coef);
    if (coef.values.size() != 4 || static_cast<int>(inliers->indices.size()) < g_.minPlaneInliers) return false;
    Eigen::Vector3f n(coef.values[0], coef.values[1], coef.values[2]);
    const float len = n.norm();
    if (!(len > 0)) return false;
    float d = coef.values[3] / len;
    n /= len;
    if (d < 0) {  // normal towards the camera, as src/geometry's Plane
      n = -n;
      d = -d;
    }
    plane->n = n;
    plane->d = d;
    return true;
  }

  // The frame's ground: the largest plane of every groundSampleStride-th pixel, kept only
  // if it holds 15% of them (GeometryStage::beginFrame's rule). Done once per frame, and
  // only when a candidate needs it.
  // A plane of the ROI that is the frame's ground seen locally: parallel within maxTiltRad
  // and its centroid on the frame ground within groundMatchM + noise.
  bool matchesFrameGround(const Plane& p, const Eigen::Vector3f& centroid) const {
    if (std::fabs(p.n.dot(frameGround_.n)) < std::cos(g_.maxTiltRad)) return false;
    const float tol = g_.groundMatchM + g_.noiseSigmas * sigmaAt(centroid.z());
    return std::fabs(frameGround_.n.dot(centroid) + frameGround_.d) <= tol;
  }

  void frameGround() {
    frameGroundDone_ = true;
    const int s = g_.groundSampleStride;
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    double sumZ = 0;
    for (int v = s / 2; v < depth_.rows; v += s) {
      const auto* row = depth_.ptr<std::uint16_t>(v);
      for (int u = s / 2; u < depth_.cols; u += s) {
        if (row[u] == 0) continue;
        const pcl::PointXYZ p = deproject(u, v, row[u]);
        if (!(p.z > 0) || p.z > g_.maxDepthM) continue;
        cloud->push_back(p);
        sumZ += static_cast<double>(p.z);
      }
    }
    if (cloud->size() < 3) return;
    pcl::IndicesPtr all(new pcl::Indices(cloud->size()));
    for (std::size_t i = 0; i < cloud->size(); ++i) (*all)[i] = static_cast<pcl::index_t>(i);
    pcl::PointIndices inliers;
    const auto meanZ = static_cast<float>(sumZ / static_cast<double>(cloud->size()));
    if (!segmentPlane(cloud, all, inlierAt(meanZ), &frameGround_, &inliers)) return;
    if (static_cast<float>(inliers.indices.size()) < 0.15f * static_cast<float>(cloud->size())) return;
    frameGroundValid_ = true;
  }

  // An unconfirmed candidate is reported as a region (up to maxRegions).
  void addRegion(const Candidate& c) {
    if (static_cast<int>(regions_.size()) >= cfg_.capacities.maxRegions) {
      stats_.add(Counter::DroppedOutputRegions);
      return;
    }
    Region r;
    r.classId = c.classId;
    for (int i = 0; i < 4; ++i) r.bbox[i] = c.bbox[i];
    regions_.push_back(r);
  }

  // The depth half for one candidate: cloud, planes, ground, top points, clusters, test.
  void verify(const Candidate& c) {
    stats_.add(Counter::RoisProcessed);
    if (!frameGroundDone_) frameGround();
    const cuboid::BrickClass& dims = cfg_.classes[static_cast<std::size_t>(c.classId)];

    // Step 4: the depth box that sees the colour ROI at any depth in range (corners and
    // edge midpoints at both depth limits, through the colour model and the extrinsics).
    float minU = 1e9f, minV = 1e9f, maxU = -1e9f, maxV = -1e9f;
    const float xs[3] = {static_cast<float>(c.roi[0]) - 0.5f, 0.5f * static_cast<float>(c.roi[0] + c.roi[2]), static_cast<float>(c.roi[2]) + 0.5f};
    const float ys[3] = {static_cast<float>(c.roi[1]) - 0.5f, 0.5f * static_cast<float>(c.roi[1] + c.roi[3]), static_cast<float>(c.roi[3]) + 0.5f};
    for (float z : {std::max(0.05f, 0.5f * g_.minDepthM), g_.maxDepthM}) {
      for (float y : ys) {
        for (float x : xs) {
          const Eigen::Vector3f pc = cuboid::deprojectPixel(calib_.color, x, y, z);
          const Eigen::Vector2f pd = cuboid::projectPoint(calib_.depth, cuboid::transformPoint(colorToDepth_, pc));
          if (!std::isfinite(pd.x()) || !std::isfinite(pd.y())) continue;
          minU = std::min(minU, pd.x());
          maxU = std::max(maxU, pd.x());
          minV = std::min(minV, pd.y());
          maxV = std::max(maxV, pd.y());
        }
      }
    }
    const int x0 = std::max(0, static_cast<int>(std::floor(minU - 1))), y0 = std::max(0, static_cast<int>(std::floor(minV - 1)));
    const int x1 = std::min(depth_.cols - 1, static_cast<int>(std::ceil(maxU + 1)));
    const int y1 = std::min(depth_.rows - 1, static_cast<int>(std::ceil(maxV + 1)));
    if (x1 < x0 || y1 < y0) return addRegion(c);

    // Step 5: the cloud, on the stride that keeps it near roiTargetPoints; each point must
    // project into the colour ROI. The organised grid is kept for the border test.
    const long bw = x1 - x0 + 1, bh = y1 - y0 + 1;
    const long cap = std::min<long>(cfg_.capacities.maxRoiPoints, g_.roiTargetPoints);
    int stride = std::max(1, g_.roiPointStride);
    while (((bw + stride - 1) / stride) * ((bh + stride - 1) / stride) > cap && stride < 64) ++stride;
    const int gw = static_cast<int>((bw + stride - 1) / stride), gh = static_cast<int>((bh + stride - 1) / stride);
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    std::vector<cv::Point2f> colorPx;
    std::vector<int> cells(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh), kNoDepth);
    std::vector<int> cellOf;
    const float rx0 = static_cast<float>(c.roi[0]) - 0.5f, rx1 = static_cast<float>(c.roi[2]) + 0.5f;
    const float ry0 = static_cast<float>(c.roi[1]) - 0.5f, ry1 = static_cast<float>(c.roi[3]) + 0.5f;
    double sumZ = 0;
    for (int gy = 0; gy < gh; ++gy) {
      const int v = y0 + gy * stride;
      const auto* row = depth_.ptr<std::uint16_t>(v);
      for (int gx = 0; gx < gw; ++gx) {
        const int u = x0 + gx * stride;
        if (row[u] == 0) continue;
        const pcl::PointXYZ p = deproject(u, v, row[u]);
        const cv::Point2f q = toColor(p);
        const std::size_t cell = static_cast<std::size_t>(gy) * static_cast<std::size_t>(gw) + static_cast<std::size_t>(gx);
        if (!(q.x >= rx0 && q.x <= rx1 && q.y >= ry0 && q.y <= ry1)) {
          cells[cell] = kOutside;
          continue;
        }
        if (!(p.z > 0) || p.z > g_.maxDepthM) continue;
        cells[cell] = static_cast<int>(cloud->size());
        cloud->push_back(p);
        colorPx.push_back(q);
        cellOf.push_back(static_cast<int>(cell));
        sumZ += static_cast<double>(p.z);
      }
    }
    const std::size_t n = cloud->size();
    stats_.add(Counter::PointsUsed, static_cast<std::uint32_t>(n));
    if (n < static_cast<std::size_t>(std::max({g_.minPlaneInliers, g_.minClusterPoints, 3}))) return addRegion(c);
    const auto meanZ = static_cast<float>(sumZ / static_cast<double>(n));
    if (meanZ < g_.minDepthM) {
      stats_.add(Counter::TooClose);
      return addRegion(c);
    }

    // Step 6: planes by repeated SACSegmentation on the points no plane has taken yet.
    std::vector<Plane> planes;
    std::vector<Eigen::Vector3f> centroids;
    std::vector<std::size_t> inlierCounts;
    std::vector<char> used(n, 0);
    pcl::IndicesPtr remaining(new pcl::Indices(n));
    for (std::size_t i = 0; i < n; ++i) (*remaining)[i] = static_cast<pcl::index_t>(i);
    const float threshold = inlierAt(meanZ);
    while (remaining->size() >= static_cast<std::size_t>(g_.minPlaneInliers)) {
      if (static_cast<int>(planes.size()) >= cfg_.capacities.maxPlanes) {
        stats_.add(Counter::PlaneCapacityReached);
        break;
      }
      Plane pl;
      pcl::PointIndices inl;
      if (!segmentPlane(cloud, remaining, threshold, &pl, &inl)) break;
      Eigen::Vector3f cen = Eigen::Vector3f::Zero();
      for (const pcl::index_t i : inl.indices) {
        used[static_cast<std::size_t>(i)] = 1;
        cen += (*cloud)[static_cast<std::size_t>(i)].getVector3fMap();
      }
      cen /= static_cast<float>(inl.indices.size());
      planes.push_back(pl);
      centroids.push_back(cen);
      inlierCounts.push_back(inl.indices.size());
      stats_.add(Counter::PlanesFound);
      pcl::IndicesPtr next(new pcl::Indices);
      for (const pcl::index_t i : *remaining) {
        if (!used[static_cast<std::size_t>(i)]) next->push_back(i);
      }
      remaining = next;
      // As GeometryStage: with a frame ground, stop at the first plane that is that ground
      // seen locally (only the ground is needed; the rest are side faces and clutter).
      if (frameGroundValid_ && matchesFrameGround(pl, cen)) break;
    }

    // Step 7: the ground, by the rules of GeometryStage::chooseGround.
    Plane ground;
    const float cosTilt = std::cos(g_.maxTiltRad);
    auto parallel = [cosTilt](const Plane& a, const Plane& b) { return std::fabs(a.n.dot(b.n)) >= cosTilt; };
    if (frameGroundValid_) {
      int best = -1;
      for (std::size_t i = 0; i < planes.size(); ++i) {
        if (!matchesFrameGround(planes[i], centroids[i])) continue;
        if (best < 0 || inlierCounts[i] > inlierCounts[static_cast<std::size_t>(best)]) best = static_cast<int>(i);
      }
      if (best >= 0) {
        ground = planes[static_cast<std::size_t>(best)];
      } else {
        ground = frameGround_;
        stats_.add(Counter::FrameGroundFallback);
      }
    } else {
      if (planes.empty()) {
        stats_.add(Counter::NoGround);
        return addRegion(c);
      }
      std::size_t best = 0;
      for (std::size_t i = 1; i < planes.size(); ++i) {
        if (parallel(planes[i], planes[0]) && planes[i].d > planes[best].d) best = i;
      }
      ground = planes[best];
    }
    // Ground basis: e1 = camera x projected into the plane (camera y if x is the normal).
    const Eigen::Vector3f& nn = ground.n;
    Eigen::Vector3f e1 = Eigen::Vector3f::UnitX() - nn.x() * nn;
    if (e1.norm() < 0.1f) e1 = Eigen::Vector3f::UnitY() - nn.y() * nn;
    e1.normalize();
    const Eigen::Vector3f e2 = nn.cross(e1);

    // Step 8: top-face candidates near k*h above the ground, of the class's colour (3x3).
    std::vector<float> heights(n);
    std::vector<int> level(n, 0);
    const auto want = static_cast<std::uint8_t>(c.classId + 1);
    for (std::size_t i = 0; i < n; ++i) {
      const pcl::PointXYZ& p = (*cloud)[i];
      const float h = ground.dist(p);
      heights[i] = h;
      const auto k = static_cast<int>(h / dims.heightM + 0.5f);  // negative heights -> 0
      if (k < 1 || k > g_.maxStackLevels) continue;
      const float noise = g_.noiseSigmas * sigmaAt(p.z);
      const float kh = static_cast<float>(k) * dims.heightM;
      if (!(h >= kh - g_.heightToleranceM - noise && h <= kh + g_.planeDistanceM + noise)) continue;
      const int cu = static_cast<int>(std::lround(colorPx[i].x)), cv = static_cast<int>(std::lround(colorPx[i].y));
      bool match = false;
      for (int dy = -1; dy <= 1 && !match; ++dy)
        for (int dx = -1; dx <= 1 && !match; ++dx) {
          const int x = cu + dx, y = cv + dy;
          match = x >= 0 && y >= 0 && x < labels_.cols && y < labels_.rows && labels_.at<std::uint8_t>(y, x) == want;
        }
      if (match) level[i] = k;
    }

    // Step 9: Euclidean clusters per stack level (KdTree), tolerance at the mean depth.
    const float tolerance = g_.clusterToleranceM +
                            meanZ * (2.2f * static_cast<float>(stride) / static_cast<float>(calib_.depth.fx) +
                                     meanZ * 1.42f * g_.noiseSigmas * g_.noiseRmsAt1mM);
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(cloud);
    bool confirmed = false;
    int clustersSeen = 0;
    for (int k = 1; k <= g_.maxStackLevels; ++k) {
      pcl::IndicesPtr idx(new pcl::Indices);
      for (std::size_t i = 0; i < n; ++i) {
        if (level[i] == k) idx->push_back(static_cast<pcl::index_t>(i));
      }
      if (idx->size() < static_cast<std::size_t>(g_.minClusterPoints)) continue;
      pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
      ec.setClusterTolerance(static_cast<double>(tolerance));
      ec.setMinClusterSize(g_.minClusterPoints);
      ec.setMaxClusterSize(static_cast<pcl::uindex_t>(n));
      ec.setSearchMethod(tree);
      ec.setInputCloud(cloud);
      ec.setIndices(idx);
      std::vector<pcl::PointIndices> clusters;
      ec.extract(clusters);
      for (const pcl::PointIndices& cl : clusters) {
        if (clustersSeen >= cfg_.capacities.maxClusters) {
          stats_.add(Counter::DroppedClusters);
          continue;
        }
        ++clustersSeen;
        if (testCluster(c, dims, k, *cloud, cl.indices, colorPx, cells, cellOf, gw, gh, stride, heights, ground, e1, e2))
          confirmed = true;
      }
    }
    if (!confirmed) addRegion(c);
  }

  // Step 10: the brick-top test of one cluster, as GeometryStage::testCluster.
  bool testCluster(const Candidate& c, const cuboid::BrickClass& dims, int level, const pcl::PointCloud<pcl::PointXYZ>& cloud,
                   const pcl::Indices& members, const std::vector<cv::Point2f>& colorPx, const std::vector<int>& cells,
                   const std::vector<int>& cellOf, int gw, int gh, int stride, const std::vector<float>& heights,
                   const Plane& ground, const Eigen::Vector3f& e1, const Eigen::Vector3f& e2) {
    stats_.add(Counter::Clusters);
    const std::size_t count = members.size();
    // 10a: cut by the image or ROI border?
    const auto margin = static_cast<float>(g_.edgeMarginPx);
    const float cw = static_cast<float>(calib_.color.width - 1) - margin, ch = static_cast<float>(calib_.color.height - 1) - margin;
    bool partial = false;
    double sumZ = 0;
    for (const pcl::index_t i : members) {
      const auto ui = static_cast<std::size_t>(i);
      sumZ += static_cast<double>(cloud[ui].z);
      const cv::Point2f& px = colorPx[ui];
      if (px.x < margin || px.y < margin || px.x > cw || px.y > ch) partial = true;
      const int gx = cellOf[ui] % gw, gy = cellOf[ui] / gw;
      const int nb[4][2] = {{gx - 1, gy}, {gx + 1, gy}, {gx, gy - 1}, {gx, gy + 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[1] < 0 || q[0] >= gw || q[1] >= gh ||
            cells[static_cast<std::size_t>(q[1]) * static_cast<std::size_t>(gw) + static_cast<std::size_t>(q[0])] == kOutside)
          partial = true;
      }
    }
    const auto zc = static_cast<float>(sumZ / static_cast<double>(count));
    const float sigma = sigmaAt(zc);
    // 10b: median height.
    std::vector<float> hs;
    hs.reserve(count);
    for (const pcl::index_t i : members) hs.push_back(heights[static_cast<std::size_t>(i)]);
    std::nth_element(hs.begin(), hs.begin() + static_cast<std::ptrdiff_t>(count / 2), hs.end());
    const float medianH = hs[count / 2];
    const float kh = static_cast<float>(level) * dims.heightM;
    const float medNoise = g_.noiseSigmas * sigma / std::sqrt(static_cast<float>(count)) + 0.25f * sigma;
    if (partial) {
      stats_.add(Counter::RejectedPartial);
      return false;
    }
    if (!(medianH >= kh - g_.heightToleranceM - medNoise && medianH <= kh + g_.planeDistanceM + medNoise)) {
      stats_.add(Counter::RejectedHeight);
      return false;
    }
    // 10c: outline in ground coordinates. pcl::ConvexHull (2-D) gives the hull and its area
    // (pcl::calculatePolygonArea), cv::minAreaRect of the hull the orientation; the extents
    // are quantiles of the points along those axes with the noise-blur correction, as in
    // GeometryStage (robust to the few points noise pushes outwards). Only points near the
    // top's height enter the outline (side-face points would widen slanted views).
    pcl::PointCloud<pcl::PointXYZ>::Ptr flat(new pcl::PointCloud<pcl::PointXYZ>);
    flat->reserve(count);
    for (const pcl::index_t i : members) {
      const auto ui = static_cast<std::size_t>(i);
      const Eigen::Vector3f p = cloud[ui].getVector3fMap();
      if (heights[ui] >= medianH - 0.5f * g_.heightToleranceM - sigmaAt(p.z()))
        flat->push_back(pcl::PointXYZ(e1.dot(p), e2.dot(p), 0.0f));
    }
    if (flat->size() < static_cast<std::size_t>(g_.minClusterPoints)) {
      flat->clear();
      for (const pcl::index_t i : members) {
        const Eigen::Vector3f p = cloud[static_cast<std::size_t>(i)].getVector3fMap();
        flat->push_back(pcl::PointXYZ(e1.dot(p), e2.dot(p), 0.0f));
      }
    }
    pcl::ConvexHull<pcl::PointXYZ> hull;
    hull.setDimension(2);
    hull.setInputCloud(flat);
    pcl::PointCloud<pcl::PointXYZ> hullPts;
    hull.reconstruct(hullPts);
    if (hullPts.size() < 3) {
      stats_.add(Counter::RejectedArea);
      return false;
    }
    std::vector<cv::Point2f> hull2;
    for (const pcl::PointXYZ& p : hullPts) hull2.emplace_back(p.x, p.y);
    const cv::RotatedRect rr = cv::minAreaRect(hull2);
    float angle = (rr.size.width >= rr.size.height ? rr.angle : rr.angle + 90.0f) * static_cast<float>(CV_PI / 180.0);
    while (angle > static_cast<float>(CV_PI / 2)) angle -= static_cast<float>(CV_PI);
    while (angle <= -static_cast<float>(CV_PI / 2)) angle += static_cast<float>(CV_PI);
    const float ux = std::cos(angle), uy = std::sin(angle);
    const std::size_t fn = flat->size();
    const float q = std::max(0.01f, 2.0f / static_cast<float>(fn));
    const auto lo = static_cast<std::size_t>(q * static_cast<float>(fn - 1));
    const std::size_t hi = fn - 1 - lo;
    float ext[2][2];
    std::vector<float> proj(fn);
    for (int axis = 0; axis < 2; ++axis) {
      for (std::size_t j = 0; j < fn; ++j) {
        const pcl::PointXYZ& p = (*flat)[j];
        proj[j] = axis == 0 ? p.x * ux + p.y * uy : -p.x * uy + p.y * ux;
      }
      std::nth_element(proj.begin(), proj.begin() + static_cast<std::ptrdiff_t>(lo), proj.end());
      ext[axis][0] = proj[lo];
      std::nth_element(proj.begin(), proj.begin() + static_cast<std::ptrdiff_t>(hi), proj.end());
      ext[axis][1] = proj[hi];
    }
    // Noise moves a point along its viewing ray, blurring each edge by sigma * |c.a| / c.z
    // (c = the cluster's direction, a = the axis); the 1% quantile sits ~0.9 sigma out.
    Eigen::Vector3f dirSum = Eigen::Vector3f::Zero();
    for (const pcl::index_t i : members) dirSum += cloud[static_cast<std::size_t>(i)].getVector3fMap();
    float blur[2];
    for (int axis = 0; axis < 2; ++axis) {
      const Eigen::Vector3f a = axis == 0 ? Eigen::Vector3f(ux * e1 + uy * e2) : Eigen::Vector3f(-uy * e1 + ux * e2);
      blur[axis] = 2.0f * 0.9f * sigma * std::fabs(a.dot(dirSum)) / dirSum.z();
    }
    const float scale = 1.0f / (1.0f - 2.0f * q);
    float rl = std::max(0.0f, (ext[0][1] - ext[0][0]) * scale - blur[0]);
    float rw = std::max(0.0f, (ext[1][1] - ext[1][0]) * scale - blur[1]);
    if (rw > rl) {  // after the correction the length is again the longer extent
      std::swap(rl, rw);
      angle += static_cast<float>(CV_PI / 2);
      if (angle > static_cast<float>(CV_PI / 2)) angle -= static_cast<float>(CV_PI);
    }
    const float mu = 0.5f * (ext[0][0] + ext[0][1]), mv = 0.5f * (ext[1][0] + ext[1][1]);
    const cv::Point2f centre2(mu * ux - mv * uy, mu * uy + mv * ux);
    const float g = static_cast<float>(stride) * zc / static_cast<float>(calib_.depth.fx);
    const float lengthM = rl + g, widthM = rw + g;
    const float area = pcl::calculatePolygonArea(hullPts) + g * (rl + rw) + g * g;
    const float inflate = sigma;
    const float hullInflate = g_.noiseSigmas * sigma;
    const float tolL = g_.sizeToleranceFrac * dims.lengthM + g_.sizeToleranceM;
    const float tolW = g_.sizeToleranceFrac * dims.widthM + g_.sizeToleranceM;
    if (lengthM < dims.lengthM - tolL || lengthM > dims.lengthM + tolL + inflate || widthM < dims.widthM - tolW ||
        widthM > dims.widthM + tolW + inflate) {
      stats_.add(Counter::RejectedArea);
      return false;
    }
    const float nominal = dims.lengthM * dims.widthM;
    if (area < nominal * (1 - g_.areaToleranceFrac) ||
        area > nominal * (1 + g_.areaToleranceFrac) + 2.0f * hullInflate * (dims.lengthM + dims.widthM)) {
      stats_.add(Counter::RejectedArea);
      return false;
    }
    // 10d: the surface parallel to the ground (PCA normal of the cluster).
    {
      Eigen::Matrix3f cov;
      Eigen::Vector4f centroid;
      // Only where the noise is small against the face (else the noise tilts the normal).
      const bool reliable = g_.noiseSigmas * sigma < 0.25f * widthM;
      if (reliable && pcl::computeMeanAndCovarianceMatrix(cloud, members, cov, centroid) >= 3) {
        float eigenvalue = 0;
        Eigen::Vector3f normal;
        pcl::eigen33(cov, eigenvalue, normal);
        const float cosA = std::min(1.0f, std::fabs(normal.normalized().dot(ground.n)));
        const float slack = std::atan2(g_.noiseSigmas * sigma, 0.5f * widthM);
        if (std::acos(cosA) > g_.maxTiltRad + slack) {
          stats_.add(Counter::RejectedTilt);
          return false;
        }
      }
    }
    // 10e: the detection at the rectangle centre and the measured height.
    Detection det;
    det.classId = c.classId;
    const Eigen::Vector3f centre = centre2.x * e1 + centre2.y * e2 + (medianH - ground.d) * ground.n;
    for (int a = 0; a < 3; ++a) det.centerM[a] = centre[a];
    const cv::Point2f px = toColor(pcl::PointXYZ(centre.x(), centre.y(), centre.z()));
    det.pixel[0] = px.x;
    det.pixel[1] = px.y;
    det.sizeM[0] = lengthM;
    det.sizeM[1] = widthM;
    det.yawRad = angle;
    det.heightM = medianH;
    const float eL = std::fabs(lengthM - dims.lengthM) / (tolL + inflate);
    const float eW = std::fabs(widthM - dims.widthM) / (tolW + inflate);
    const float eH = std::fabs(medianH - kh) / (g_.heightToleranceM + medNoise + g_.planeDistanceM);
    det.score = clamp01(1.0f - (eL + eW + eH) / 3.0f);
    addDetection(det);
    return true;
  }

  // Two candidates confirming one top: keep the better score (half a width apart).
  void addDetection(const Detection& d) {
    const float minSep = 0.5f * cfg_.classes[static_cast<std::size_t>(d.classId)].widthM;
    for (Detection& kept : detections_) {
      if (kept.classId != d.classId) continue;
      const float dx = kept.centerM[0] - d.centerM[0], dy = kept.centerM[1] - d.centerM[1], dz = kept.centerM[2] - d.centerM[2];
      if (dx * dx + dy * dy + dz * dz < minSep * minSep) {
        stats_.add(Counter::DuplicateDetections);
        if (d.score > kept.score) kept = d;
        return;
      }
    }
    if (static_cast<int>(detections_.size()) >= cfg_.capacities.maxDetections) {
      stats_.add(Counter::DroppedDetections);
      return;
    }
    detections_.push_back(d);
  }

  Config cfg_;
  cuboid::GeometryParams g_;
  cuboid::CameraCalibration calib_;
  cuboid::Extrinsics colorToDepth_;
  std::vector<const char*> names_;
  cv::Mat hsv_, labels_, taken_, mask_, tmp_, classMask_, depth_;
  Plane frameGround_;
  bool frameGroundDone_ = false, frameGroundValid_ = false;
};

constexpr const char* kUsage =
    "usage: cuboid_peers RECORDING [--config FILE] [--cpu-time] [--repeat N]\n"
    "The cuboid method on OpenCV + PCL (the reference of `cuboid compare`); prints the\n"
    "detection JSON Lines of RECORDING.md on stdout, one line a frame, with \"ms\":\n"
    "wall time of the frame's processing, or with --cpu-time the process CPU time (robust\n"
    "on a loaded machine; `cuboid compare` uses it for every approach). --repeat N\n"
    "processes each frame N times (1..20) and reports the fastest; the output is the first\n"
    "run's.\n";

// Milliseconds of the chosen clock.
double nowMs(bool cpu) {
  if (!cpu)
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
  timespec ts{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

}  // namespace

int main(int argc, char** argv) {
  // PCL reports degenerate RANSAC samples on stderr, a line per sample; they are normal
  // here (sparse ROIs) and printing them would only slow the reference down.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  // One core, like our detector (and the board's budget): OpenCV's worker threads would
  // otherwise make the per-frame times incomparable (and CPU time include their spinning).
  cv::setNumThreads(1);
  const char* dir = nullptr;
  const char* configPath = nullptr;
  bool cpuTime = false;
  int repeat = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (std::strcmp(argv[i], "--cpu-time") == 0) {
      cpuTime = true;
    } else if (std::strcmp(argv[i], "--repeat") == 0 && i + 1 < argc) {
      char* end = nullptr;
      const long v = std::strtol(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0' || v < 1 || v > 20) {
        std::fprintf(stderr, "cuboid_peers: --repeat \"%s\": expected a number in 1..20\n", argv[i]);
        return 2;
      }
      repeat = static_cast<int>(v);
    } else if (std::strcmp(argv[i], "--config") == 0 && i + 1 < argc) {
      configPath = argv[++i];
    } else if (argv[i][0] != '-' && dir == nullptr) {
      dir = argv[i];
    } else {
      std::fprintf(stderr, "cuboid_peers: unexpected argument \"%s\"\n%s", argv[i], kUsage);
      return 2;
    }
  }
  if (dir == nullptr) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  // The configuration: the built-in default or the same JSON file `cuboid` reads.
  Config config = Config::defaults();
  if (configPath != nullptr) {
    cuboid::Sys& sys = cuboid::posixSys();
    const std::int64_t size = sys.fileSize(configPath);
    if (size < 0 || size > (1 << 20)) {
      std::fprintf(stderr, "cuboid_peers: %s: cannot read (or larger than 1 MiB)\n", configPath);
      return 1;
    }
    std::string text(static_cast<std::size_t>(size), '\0');
    const std::int64_t got = cuboid::readWholeFile(sys, configPath, text.data(), text.size());
    auto parsed = cuboid::io::parseConfigJson(
        cuboid::ByteSpan(reinterpret_cast<const unsigned char*>(text.data()), static_cast<std::size_t>(got < 0 ? 0 : got)));
    if (got < 0 || !parsed.isOk()) {
      std::fprintf(stderr, "cuboid_peers: %s: %s\n", configPath, got < 0 ? "cannot read" : parsed.status().message());
      return 1;
    }
    config = parsed.value();
  }
  const cuboid::Status valid = config.validate();
  if (!valid.isOk()) {
    std::fprintf(stderr, "cuboid_peers: %s\n", valid.message());
    return 1;
  }
  auto source = cuboid::ReplaySource::open(cuboid::posixSys(), dir);
  if (!source.isOk()) {
    std::fprintf(stderr, "cuboid_peers: %s\n", source.status().message());
    return 1;
  }
  PeerDetector peer(config, source.value()->calibration());
  std::vector<unsigned char> line(cuboid::io::detectionLineCapacity(static_cast<std::size_t>(config.capacities.maxDetections),
                                                                    static_cast<std::size_t>(config.capacities.maxRegions)));
  cuboid::Frame frame;
  for (;;) {
    auto st = source.value()->next(frame);
    if (!st.isOk()) {
      std::fprintf(stderr, "cuboid_peers: %s\n", st.status().message());
      return 1;
    }
    if (st.value() == cuboid::SourceState::End) break;
    if (st.value() == cuboid::SourceState::Skipped) {
      std::fprintf(stderr, "cuboid_peers: skipped: %s\n", source.value()->lastSkip().message());
      continue;
    }
    double t0 = nowMs(cpuTime);
    peer.process(frame);
    double best = nowMs(cpuTime) - t0;
    // The output is the first run's (PCL's sampling need not repeat itself); the repeats
    // are timed only.
    const std::vector<Detection> detections = peer.detections_;
    const std::vector<Region> regions = peer.regions_;
    const cuboid::FrameStats stats = peer.stats_;
    for (int k = 1; k < repeat; ++k) {
      t0 = nowMs(cpuTime);
      peer.process(frame);
      best = std::min(best, nowMs(cpuTime) - t0);
    }
    cuboid::FrameResult r;
    r.frame = frame.number;
    r.ms = best;
    r.detections = cuboid::Span<const Detection>(detections.data(), detections.size());
    r.regions = cuboid::Span<const Region>(regions.data(), regions.size());
    r.stats = stats;
    const std::size_t n = cuboid::io::formatDetectionLine(r, peer.classNames(), cuboid::MutableByteSpan(line.data(), line.size()));
    if (n == 0) {
      std::fprintf(stderr, "cuboid_peers: frame %u: detection line too long\n", r.frame);
      return 1;
    }
    std::fwrite(line.data(), 1, n, stdout);
  }
  return 0;
}
