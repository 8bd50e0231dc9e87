// SPDX-License-Identifier: MIT
// Test helper: ray-cast depth (and colour class maps) of a ground plane with boxes.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "cuboid/camera.h"
#include "cuboid/image_view.h"
#include "geometry/ransac_plane.h"

namespace cuboid::test {

/// D435-like calibration: depth 848x480 (fx 418.26, D435.md sec. 6), colour 640x360
/// (fx 454.04), depth->colour translation +15 mm in x (same section).
inline CameraCalibration d435Calibration(bool distortColor = false) {
  CameraCalibration c;
  c.depthScaleM = 0.001;
  c.depth = Intrinsics{848, 480, 418.26, 418.26, 424.16, 238.24, DistortionModel::None, {0, 0, 0, 0, 0}};
  c.color = Intrinsics{640, 360, 454.04, 454.21, 323.48, 180.95, DistortionModel::None, {0, 0, 0, 0, 0}};
  if (distortColor) {
    c.color.model = DistortionModel::BrownConrady;
    c.color.coeffs[0] = 0.12;
    c.color.coeffs[1] = -0.25;
    c.color.coeffs[2] = 0.001;
    c.color.coeffs[3] = -0.0008;
    c.color.coeffs[4] = 0.1;
  }
  c.depthToColor.translation[0] = 0.01508;
  c.depthToColor.translation[1] = 0.000005;
  c.depthToColor.translation[2] = 0.00017;
  return c;
}

/// A box standing on the ground (or on `baseM` of other boxes). (a, b) is its footprint
/// centre in ground coordinates (a along e1 = camera x on the ground, b along e2).
struct SynthBox {
  float a = 0, b = 0;
  float yawRad = 0;  ///< long axis from e1 towards e2
  float lengthM = 0.30f, widthM = 0.20f, heightM = 0.20f;
  float baseM = 0;   ///< bottom face above the ground
  int classId = 0;
  float plateLengthM = 0;  ///< a band this long across the top's centre, brick-wide, of no
                           ///< class colour (a white magnet plate); 0 = none. Class map only.
};

/// A camera at cameraHeightM above a flat ground, pitched down by pitchRad (pi/2 = nadir),
/// looking at boxes. Everything is expressed in the depth camera frame.
struct SynthScene {
  CameraCalibration calib = d435Calibration();
  float cameraHeightM = 2.0f;
  float pitchRad = 0.8f;
  std::vector<SynthBox> boxes;
  float noiseRmsAt1mM = 0.004f;  ///< z^2 noise (D435.md sec. 6), 0 = exact
  float holeFraction = 0.02f;    ///< random missing pixels
  std::uint64_t seed = 7;

  // Ground plane n.p + d = 0 (n towards the camera) and its basis.
  Plane ground() const {
    Plane p;
    p.n[0] = 0;
    p.n[1] = -std::cos(pitchRad);
    p.n[2] = -std::sin(pitchRad);
    p.d = cameraHeightM;
    return p;
  }
  void basis(float e1[3], float e2[3]) const {
    const Plane g = ground();
    e1[0] = 1;
    e1[1] = 0;
    e1[2] = 0;
    e2[0] = g.n[1] * e1[2] - g.n[2] * e1[1];
    e2[1] = g.n[2] * e1[0] - g.n[0] * e1[2];
    e2[2] = g.n[0] * e1[1] - g.n[1] * e1[0];
  }
  /// Ground coordinate b where the optical axis meets the ground.
  float axisB() const { return cameraHeightM / std::tan(pitchRad); }
  /// Point at ground coordinates (a, b) and height h, depth frame.
  Point3f at(float a, float b, float h) const {
    const Plane g = ground();
    float e1[3], e2[3];
    basis(e1, e2);
    const float off = h - g.d;
    return Point3f{a * e1[0] + b * e2[0] + off * g.n[0], a * e1[1] + b * e2[1] + off * g.n[1],
                   a * e1[2] + b * e2[2] + off * g.n[2]};
  }
  /// True top-face centre of box i.
  Point3f topCenter(std::size_t i) const {
    const SynthBox& k = boxes[i];
    return at(k.a, k.b, k.baseM + k.heightM);
  }

  /// Nearest hit of the ray o + t r (t > 0): returns t (or -1) and the label (0 ground,
  /// i+1 box i).
  float cast(const float o[3], const float r[3], int* label) const {
    const Plane g = ground();
    float best = -1;
    *label = -1;
    const float nr = g.n[0] * r[0] + g.n[1] * r[1] + g.n[2] * r[2];
    if (nr < 0) {
      const float t = -(g.n[0] * o[0] + g.n[1] * o[1] + g.n[2] * o[2] + g.d) / nr;
      if (t > 0) {
        best = t;
        *label = 0;
      }
    }
    float e1[3], e2[3];
    basis(e1, e2);
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const SynthBox& k = boxes[i];
      const float c = std::cos(k.yawRad), s = std::sin(k.yawRad);
      float ax[3], ay[3];
      for (int j = 0; j < 3; ++j) {
        ax[j] = c * e1[j] + s * e2[j];
        ay[j] = -s * e1[j] + c * e2[j];
      }
      const Point3f cp = at(k.a, k.b, k.baseM + k.heightM / 2);
      const float oc[3] = {o[0] - cp.x, o[1] - cp.y, o[2] - cp.z};
      const float* axes[3] = {ax, ay, g.n};
      const float half[3] = {k.lengthM / 2, k.widthM / 2, k.heightM / 2};
      float tmin = -1e30f, tmax = 1e30f;
      bool miss = false;
      for (int j = 0; j < 3 && !miss; ++j) {
        const float ol = oc[0] * axes[j][0] + oc[1] * axes[j][1] + oc[2] * axes[j][2];
        const float rl = r[0] * axes[j][0] + r[1] * axes[j][1] + r[2] * axes[j][2];
        if (std::fabs(rl) < 1e-12f) {
          if (std::fabs(ol) > half[j]) miss = true;
          continue;
        }
        float t0 = (-half[j] - ol) / rl, t1 = (half[j] - ol) / rl;
        if (t0 > t1) std::swap(t0, t1);
        tmin = std::max(tmin, t0);
        tmax = std::min(tmax, t1);
        if (tmin > tmax) miss = true;
      }
      if (miss || tmin <= 0) continue;
      if (best < 0 || tmin < best) {
        best = tmin;
        *label = static_cast<int>(i) + 1;
      }
    }
    return best;
  }

  /// Renders Z16 depth (depth_scale units, 0 = hole) with z^2 noise and holes.
  void renderDepth(Image<std::uint16_t>& depth, Image<std::uint8_t>* labels = nullptr) const {
    const Intrinsics& in = calib.depth;
    depth.allocate(in.width, in.height);
    if (labels) labels->allocate(in.width, in.height);
    SplitMix64 rng(seed);
    auto uniform = [&rng]() { return static_cast<float>(rng.next() >> 40) / 16777216.0f; };
    const float o[3] = {0, 0, 0};
    for (int v = 0; v < in.height; ++v) {
      for (int u = 0; u < in.width; ++u) {
        const float r[3] = {static_cast<float>((u - in.ppx) / in.fx), static_cast<float>((v - in.ppy) / in.fy), 1.0f};
        int label = -1;
        float z = cast(o, r, &label);
        if (labels) labels->at(u, v) = static_cast<std::uint8_t>(label + 1);
        if (z <= 0 || uniform() < holeFraction) continue;
        float gauss = -6;  // Irwin-Hall: sum of 12 uniforms - 6 ~ N(0, 1)
        for (int k = 0; k < 12; ++k) gauss += uniform();
        z += noiseRmsAt1mM * z * z * gauss;
        const double raw = std::round(static_cast<double>(z) / calib.depthScaleM);
        if (raw <= 0 || raw > 65535) continue;
        depth.at(u, v) = static_cast<std::uint16_t>(raw);
      }
    }
  }

  /// Whether the hit o + t r on box k lies on its top face within its plate band.
  bool onPlate(const SynthBox& k, const float o[3], const float r[3], float t) const {
    if (!(k.plateLengthM > 0)) return false;
    float e1[3], e2[3];
    basis(e1, e2);
    const Plane g = ground();
    const float c = std::cos(k.yawRad), s = std::sin(k.yawRad);
    const Point3f cp = at(k.a, k.b, k.baseM + k.heightM / 2);
    float along = 0, up = 0;
    for (int j = 0; j < 3; ++j) {
      const float d = o[j] + t * r[j] - (j == 0 ? cp.x : j == 1 ? cp.y : cp.z);
      along += d * (c * e1[j] + s * e2[j]);
      up += d * g.n[j];
    }
    return std::fabs(along) <= 0.5f * k.plateLengthM && up > 0.5f * k.heightM - 1e-3f;
  }

  /// Colour-sized class map (class+1 of the box seen, 0 ground/none), cast from the
  /// colour camera (pinhole part only).
  void renderClassMap(Image<std::uint8_t>& map) const {
    const Intrinsics& in = calib.color;
    map.allocate(in.width, in.height);
    const Extrinsics toDepth = invert(calib.depthToColor);
    const float o[3] = {static_cast<float>(toDepth.translation[0]), static_cast<float>(toDepth.translation[1]),
                        static_cast<float>(toDepth.translation[2])};
    const double* R = toDepth.rotation;
    for (int v = 0; v < in.height; ++v) {
      for (int u = 0; u < in.width; ++u) {
        const Eigen::Vector3f rc = deprojectPixel(in, static_cast<float>(u), static_cast<float>(v), 1.0f);
        const double x = rc.x(), y = rc.y(), z = rc.z();
        const float r[3] = {static_cast<float>(R[0] * x + R[1] * y + R[2] * z), static_cast<float>(R[3] * x + R[4] * y + R[5] * z),
                            static_cast<float>(R[6] * x + R[7] * y + R[8] * z)};
        int label = -1;
        const float t = cast(o, r, &label);
        if (label >= 1 && onPlate(boxes[static_cast<std::size_t>(label - 1)], o, r, t)) label = 0;
        map.at(u, v) = label >= 1 ? static_cast<std::uint8_t>(boxes[static_cast<std::size_t>(label - 1)].classId + 1) : 0;
      }
    }
  }

  /// The enlarged colour box of box i as the colour stage would give it: the bounding box
  /// of its 8 corners in colour, grown by `enlarge` a side and `marginPx`, clipped.
  void colorRoi(std::size_t i, int roi[4], float enlarge = 0.25f, int marginPx = 6) const {
    const SynthBox& k = boxes[i];
    float e1[3], e2[3];
    basis(e1, e2);
    const float c = std::cos(k.yawRad), s = std::sin(k.yawRad);
    float minU = 1e9f, minV = 1e9f, maxU = -1e9f, maxV = -1e9f;
    for (int corner = 0; corner < 8; ++corner) {
      const float la = ((corner & 1) ? 0.5f : -0.5f) * k.lengthM, lb = ((corner & 2) ? 0.5f : -0.5f) * k.widthM;
      const float h = k.baseM + ((corner & 4) ? k.heightM : 0.0f);
      const Point3f p = at(k.a + c * la - s * lb, k.b + s * la + c * lb, h);
      const Eigen::Vector3f pc = transformPoint(calib.depthToColor, Eigen::Vector3f(p.x, p.y, p.z));
      const Eigen::Vector2f px = projectPoint(calib.color, pc);
      minU = std::min(minU, px.x());
      maxU = std::max(maxU, px.x());
      minV = std::min(minV, px.y());
      maxV = std::max(maxV, px.y());
    }
    const float gu = std::max(enlarge * (maxU - minU), static_cast<float>(marginPx));
    const float gv = std::max(enlarge * (maxV - minV), static_cast<float>(marginPx));
    roi[0] = std::max(0, static_cast<int>(std::floor(minU - gu)));
    roi[1] = std::max(0, static_cast<int>(std::floor(minV - gv)));
    roi[2] = std::min(calib.color.width - 1, static_cast<int>(std::ceil(maxU + gu)));
    roi[3] = std::min(calib.color.height - 1, static_cast<int>(std::ceil(maxV + gv)));
  }
};

}  // namespace cuboid::test
