// SPDX-License-Identifier: MIT
// fp_probe: a fixed floating-point workload through cuboid_core, printed bit-exactly, so
// scripts/test-arm.sh can require identical output from the host and the ARM build.
//
// Why it exists: until the detector lands, `cuboid` prints nothing numeric. This program
// exercises the code paths where architectures diverge (docs/ARM.md): a*b+c chains that a
// compiler may fuse into FMA (Brown-Conrady distortion, 3x3 transforms), Eigen products
// and reductions (NEON vs SSE vs scalar), sqrt, float<->double and float->int conversion.
// It is also the workload of scripts/count-insns.sh (one "frame" = one 848x480 depth grid).
//
// Usage: fp_probe [FRAMES]   (default 1; prints one line per stage, hashes of the bits)
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <Eigen/Core>

#include "cuboid/camera.h"

namespace {

// splitmix64 (Steele, Lea, Flood 2014): the same integer sequence on every target.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1) from the top 24 bits: exact in float, no rounding involved.
  float unit() { return static_cast<float>(next() >> 40) * (1.0f / 16777216.0f); }
};

// FNV-1a over the bit patterns, so a one-ulp difference changes the hash.
struct BitHash {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void add(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      h ^= (v >> (8 * i)) & 0xffu;
      h *= 0x100000001b3ull;
    }
  }
  void add(float f) {
    std::uint32_t b = 0;
    std::memcpy(&b, &f, sizeof b);
    add(static_cast<std::uint64_t>(b));
  }
  void add(double d) {
    std::uint64_t b = 0;
    std::memcpy(&b, &d, sizeof b);
    add(b);
  }
};

// A D435-like calibration (848x480 depth, 1280x720 colour with Brown-Conrady), made-up
// but realistic values: D435.md gives the ranges.
cuboid::CameraCalibration probeCalibration() {
  cuboid::CameraCalibration c;
  c.depth = {848, 480, 421.3, 421.3, 424.1, 239.7, cuboid::DistortionModel::None, {0, 0, 0, 0, 0}};
  c.color = {1280, 720, 912.4, 911.8, 641.2, 362.9, cuboid::DistortionModel::BrownConrady,
             {0.1113, -0.2347, 0.0012, -0.0009, 0.1021}};
  const double r[9] = {0.99998, -0.00521, 0.00312, 0.00520, 0.99998, 0.00250, -0.00313, -0.00248, 0.99999};
  const double t[3] = {0.01502, 0.00011, 0.00032};
  std::memcpy(c.depthToColor.rotation, r, sizeof r);
  std::memcpy(c.depthToColor.translation, t, sizeof t);
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  const long frames = argc > 1 ? std::strtol(argv[1], nullptr, 10) : 1;
  if (frames <= 0 || frames > 1000) {
    std::fprintf(stderr, "usage: fp_probe [FRAMES 1..1000]\n");
    return 2;
  }
  const cuboid::CameraCalibration calib = probeCalibration();
  SplitMix64 rng{42};
  BitHash hDeproject, hProject, hEigen, hConvert;  // one per stage: a mismatch names it
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();  // plane-fit style accumulation
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  // A 4x4 float homogeneous transform: the shape Eigen vectorizes (4 floats = one SSE or
  // NEON register), where NEON's pmadd is a fused multiply-add.
  Eigen::Matrix4f toColor = Eigen::Matrix4f::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) toColor(r, c) = static_cast<float>(calib.depthToColor.rotation[3 * r + c]);
    toColor(r, 3) = static_cast<float>(calib.depthToColor.translation[r]);
  }
  std::int64_t pixelSum = 0;
  long valid = 0;

  for (long f = 0; f < frames; ++f) {
    for (int v = 0; v < calib.depth.height; v += 2) {
      for (int u = 0; u < calib.depth.width; u += 2) {
        // 1. Depth 0.3..8 m: deproject (pinhole), move to colour, project with distortion.
        const float z = 0.3f + 7.7f * rng.unit();
        const Eigen::Vector3f p = cuboid::deprojectPixel(calib.depth, static_cast<float>(u), static_cast<float>(v), z);
        hDeproject.add(p.x());
        hDeproject.add(p.y());
        const Eigen::Vector3f q = cuboid::transformPoint(calib.depthToColor, p);
        const Eigen::Vector2f px = cuboid::projectPoint(calib.color, q);
        hProject.add(px.x());
        hProject.add(px.y());
        // 2. Eigen: outer-product accumulation and a matrix-vector product.
        const Eigen::Vector3d qd = q.cast<double>();
        scatter += qd * qd.transpose();
        const Eigen::Vector4f qh = toColor * (toColor * Eigen::Vector4f(p.x(), p.y(), p.z(), 1.0f));
        hEigen.add(qh.x());
        hEigen.add(qh.z());
        sum += qd;
        // 3. float -> int rounding of in-range values (out-of-range is UB: never done here).
        if (px.x() >= 0.0f && px.x() < 1280.0f && px.y() >= 0.0f && px.y() < 720.0f) {
          pixelSum += static_cast<std::int64_t>(px.x() + 0.5f) + 1280 * static_cast<std::int64_t>(px.y() + 0.5f);
          ++valid;
        }
      }
    }
    const Eigen::Vector3d mean = sum / static_cast<double>(valid > 0 ? valid : 1);
    const Eigen::Matrix3d cov = scatter / static_cast<double>(valid > 0 ? valid : 1) - mean * mean.transpose();
    const Eigen::Matrix3d m2 = cov * cov;
    for (int i = 0; i < 9; ++i) hEigen.add(m2.data()[i]);
    hEigen.add(cov.norm());
    hEigen.add(mean.normalized().dot(Eigen::Vector3d(0.0, -1.0, 0.0)));
  }
  hConvert.add(static_cast<std::uint64_t>(pixelSum));
  hConvert.add(static_cast<std::uint64_t>(valid));

  // %a prints the exact binary value; the hashes cover every intermediate.
  std::printf("frames %ld\n", frames);
  std::printf("deproject %016" PRIx64 "\n", hDeproject.h);
  std::printf("project   %016" PRIx64 "\n", hProject.h);
  std::printf("eigen     %016" PRIx64 "\n", hEigen.h);
  std::printf("convert   %016" PRIx64 " valid %ld\n", hConvert.h, valid);
  std::printf("mean      %a %a %a\n", sum.x(), sum.y(), sum.z());
  return 0;
}
