// SPDX-License-Identifier: MIT
// Real data: the table plane of pcl_mosd_boxes (Kinect-class organised depth, plane labels).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "geometry/geometry_stage.h"
#include "test_paths.h"

namespace cuboid {
namespace {

// A tiny P5 16-bit reader for this test only (the io module's reader replaces it when
// that branch lands). Returns false with a message naming the file and the problem.
bool readPgm16(const std::string& path, Image<std::uint16_t>& img, std::string* error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return *error = path + ": cannot open", false;
  std::string magic;
  int w = 0, h = 0, maxval = 0;
  f >> magic >> w >> h >> maxval;
  if (magic != "P5" || w <= 0 || h <= 0 || maxval != 65535) return *error = path + ": not a 16-bit P5 header", false;
  f.get();  // the single whitespace after maxval
  std::vector<unsigned char> bytes(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 2);
  f.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (f.gcount() != static_cast<std::streamsize>(bytes.size())) return *error = path + ": truncated pixel data", false;
  img.allocate(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)) * 2;
      img.at(x, y) = static_cast<std::uint16_t>((bytes[i] << 8) | bytes[i + 1]);
    }
  return true;
}

// Just enough of camera.json for this recording: the number after `"key":` inside the
// object that follows `"section"` (the io module's parser replaces it when it lands).
double jsonNumber(const std::string& text, const std::string& section, const std::string& key) {
  std::size_t at = section.empty() ? 0 : text.find("\"" + section + "\"");
  if (at == std::string::npos) return std::nan("");
  at = text.find("\"" + key + "\"", at);
  if (at == std::string::npos) return std::nan("");
  at = text.find(':', at);
  return at == std::string::npos ? std::nan("") : std::strtod(text.c_str() + at + 1, nullptr);
}

TEST(RealData, FindsTablePlaneInMosdBoxes) {
  CUBOID_REALDATA_DIR_OR_SKIP(root);
  const std::string dir = root + "/pcl_mosd_boxes";
  std::ifstream jf(dir + "/camera.json");
  ASSERT_TRUE(jf) << dir << "/camera.json: cannot open";
  std::stringstream js;
  js << jf.rdbuf();
  const std::string json = js.str();
  CameraCalibration calib;
  calib.depthScaleM = jsonNumber(json, "", "depth_scale");
  for (Intrinsics* in : {&calib.depth, &calib.color}) {
    const std::string s = in == &calib.depth ? "depth" : "color";
    in->width = static_cast<int>(jsonNumber(json, s, "width"));
    in->height = static_cast<int>(jsonNumber(json, s, "height"));
    in->fx = jsonNumber(json, s, "fx");
    in->fy = jsonNumber(json, s, "fy");
    in->ppx = jsonNumber(json, s, "ppx");
    in->ppy = jsonNumber(json, s, "ppy");
  }
  ASSERT_TRUE(validateCalibration(calib).isOk()) << validateCalibration(calib).message();

  // Kinect-class structured light: about 1.5 mm RMS at 1 m, growing with z^2 (Khoshelham &
  // Elberink 2012); 3 mm leaves room for its quantisation steps.
  Config config = Config::defaults();
  config.geometry.noiseRmsAt1mM = 0.003f;
  config.geometry.groundSampleStride = 4;
  GeometryStage stage;
  ASSERT_TRUE(stage.configure(config, calib).isOk());
  InlierModel model;
  model.baseM = config.geometry.planeDistanceM;
  model.rmsAt1mM = config.geometry.noiseRmsAt1mM;
  model.sigmas = config.geometry.noiseSigmas;
  model.maxM = config.geometry.maxPlaneDistanceM;

  int frames = 0, verified = 0;
  for (int frame = 0;; ++frame) {
    char name[32];
    std::snprintf(name, sizeof(name), "/%06d", frame);
    Image<std::uint16_t> depth, labels;
    std::string error;
    if (!readPgm16(dir + name + ".depth.pgm", depth, &error)) {
      ASSERT_GT(frame, 0) << error;
      break;
    }
    ASSERT_TRUE(readPgm16(dir + name + ".label.pgm", labels, &error)) << error;
    FrameStats stats;
    stage.beginFrame(depth.view().asConst(), stats);
    const Plane* table = stage.frameGround();
    ASSERT_NE(table, nullptr) << "frame " << frame;
    // Every table-labelled pixel (full resolution) against the fitted plane.
    long tablePx = 0, tableIn = 0, objectPx = 0, objectIn = 0;
    for (int v = 0; v < depth.height(); ++v) {
      for (int u = 0; u < depth.width(); ++u) {
        const std::uint16_t raw = depth.at(u, v), label = labels.at(u, v);
        if (raw == 0) continue;
        const Point3f p = stage.registration().deprojectDepth(u, v, raw);
        const bool in = std::fabs(table->signedDistance(p)) < model.thresholdAt(p.z);
        if (label >= 1 && label <= 9) {
          ++tablePx;
          tableIn += in;
        } else if (label >= 20) {
          ++objectPx;
          objectIn += in;
        }
      }
    }
    ASSERT_GT(tablePx, 1000) << "frame " << frame;
    const double share = static_cast<double>(tableIn) / static_cast<double>(tablePx);
    std::printf("[ realdata ] frame %2d: %.2f%% of %ld table pixels are inliers; %.1f%% of %ld object pixels\n", frame,
                100 * share, tablePx, objectPx ? 100.0 * static_cast<double>(objectIn) / static_cast<double>(objectPx) : 0.0,
                objectPx);
    EXPECT_GE(share, 0.95) << "frame " << frame;
    EXPECT_LT(static_cast<double>(objectIn), 0.15 * static_cast<double>(objectPx)) << "frame " << frame;

    // These boxes are not bricks: each object's enlarged box, verified as every class,
    // must confirm nothing (README: any detection is a false positive).
    for (int object = 2; object <= 9; ++object) {
      int box[4] = {1 << 20, 1 << 20, -1, -1};
      for (int v = 0; v < labels.height(); ++v)
        for (int u = 0; u < labels.width(); ++u)
          if (labels.at(u, v) >= 10 && labels.at(u, v) / 10 + 1 == object) {
            box[0] = std::min(box[0], u);
            box[1] = std::min(box[1], v);
            box[2] = std::max(box[2], u);
            box[3] = std::max(box[3], v);
          }
      if (box[2] < 0) continue;
      const int gu = std::max(6, (box[2] - box[0]) / 4), gv = std::max(6, (box[3] - box[1]) / 4);
      RoiRequest req;
      req.colorRoi[0] = std::max(0, box[0] - gu);
      req.colorRoi[1] = std::max(0, box[1] - gv);
      req.colorRoi[2] = std::min(639, box[2] + gu);
      req.colorRoi[3] = std::min(479, box[3] + gv);
      for (int cls = 0; cls < 4; ++cls) {
        req.classId = cls;
        FixedVector<Detection> out(4);
        const RoiOutcome outcome = stage.verify(req, depth.view().asConst(), out, stats);
        EXPECT_NE(outcome, RoiOutcome::Confirmed) << "frame " << frame << " object " << object << " class " << cls;
        ++verified;
      }
    }
    ++frames;
  }
  EXPECT_EQ(frames, 14);
  EXPECT_GT(verified, 14 * 4);
}

}  // namespace
}  // namespace cuboid
