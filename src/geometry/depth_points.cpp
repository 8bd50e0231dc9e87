// SPDX-License-Identifier: MIT
// Depth <-> colour registration (intrinsics, extrinsics, Brown-Conrady).
#include "geometry/depth_points.h"

#include <cmath>
#include <cstring>
#include <type_traits>

namespace cuboid {
namespace {

// Four floats in one register (GCC/Clang vector extension: SSE on x86-64, NEON on aarch64).
// Element-wise + - * / are the IEEE single-precision operations of the scalar code, and
// -ffp-contract=off keeps them unfused, so a lane holds exactly the scalar result.
using Float4 = float __attribute__((vector_size(16)));
using Int4 = std::int32_t __attribute__((vector_size(16)));
using UInt16x4 = std::uint16_t __attribute__((vector_size(8)));

// One float in every lane (an exact copy: no arithmetic).
inline Float4 splat(float v) { return Float4{v, v, v, v}; }

// Colour-frame point -> colour pixel: the second half of depthPointToColor. Shared by it and
// mapRow, so both run the same float operations in the same order (bit-identical results).
// The coefficients are floats, or (for mapRow's vector loop) Float4 with the float in every
// lane: the same operations lane by lane, without broadcasting each coefficient at every use.
template <typename F>
struct ColorProjectionT {
  F fx, fy, ppx, ppy;
  F k[5];
  bool pinhole;
  // The projection of a point in front of the camera (z > 0), for one float or for a vector
  // of four (mapRow): the same operations in the same order, so the same bits lane by lane.
  template <typename T>
  void project(T x, T y, T z, T* cu, T* cv) const {
    // Normalised coordinates, then Brown-Conrady (OpenCV coefficient order k1 k2 p1 p2 k3,
    // as librealsense's rs2_distortion), then the colour intrinsics.
    T xn = x / z, yn = y / z;
    if (!pinhole) {
      const T r2 = xn * xn + yn * yn;
      const T radial = 1.0f + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
      const T xd = xn * radial + 2.0f * k[2] * xn * yn + k[3] * (r2 + 2.0f * xn * xn);
      const T yd = yn * radial + k[2] * (r2 + 2.0f * yn * yn) + 2.0f * k[3] * xn * yn;
      xn = xd;
      yn = yd;
    }
    *cu = xn * fx + ppx;
    *cv = yn * fy + ppy;
  }
  void apply(float x, float y, float z, float* cu, float* cv) const {
    if (!(z > 0)) {
      *cu = std::nanf("");
      *cv = std::nanf("");
      return;
    }
    project(x, y, z, cu, cv);
  }
};
using ColorProjection = ColorProjectionT<float>;

// Depth frame -> colour frame (R p + t): the first half of depthPointToColor, for one float
// or a vector of four (coefficients as in ColorProjectionT).
template <typename F>
struct RigidTransformT {
  F r[9], t[3];
  template <typename T>
  void apply(T px, T py, T pz, T* x, T* y, T* z) const {
    *x = r[0] * px + r[1] * py + r[2] * pz + t[0];
    *y = r[3] * px + r[4] * py + r[5] * pz + t[1];
    *z = r[6] * px + r[7] * py + r[8] * pz + t[2];
  }
  void apply(const Point3f& p, float* x, float* y, float* z) const { apply(p.x, p.y, p.z, x, y, z); }
};
using RigidTransform = RigidTransformT<float>;

// Lane-wise mask ? a : b for a mask of all-ones / all-zeros lanes (a vector comparison).
inline Float4 select(Int4 mask, Float4 a, Float4 b) {
  Int4 ia, ib;
  std::memcpy(&ia, &a, sizeof ia);
  std::memcpy(&ib, &b, sizeof ib);
  const Int4 r = (ia & mask) | (ib & ~mask);
  Float4 out;
  std::memcpy(&out, &r, sizeof out);
  return out;
}

}  // namespace

void DepthRegistration::configure(const CameraCalibration& calib) {
  calib_ = calib;
  colorToDepth_ = invert(calib.depthToColor);
  for (int i = 0; i < 9; ++i) r_[i] = static_cast<float>(calib.depthToColor.rotation[i]);
  for (int i = 0; i < 3; ++i) t_[i] = static_cast<float>(calib.depthToColor.translation[i]);
  scale_ = static_cast<float>(calib.depthScaleM);
  dfx_ = static_cast<float>(calib.depth.fx);
  dfy_ = static_cast<float>(calib.depth.fy);
  dppx_ = static_cast<float>(calib.depth.ppx);
  dppy_ = static_cast<float>(calib.depth.ppy);
  cfx_ = static_cast<float>(calib.color.fx);
  cfy_ = static_cast<float>(calib.color.fy);
  cppx_ = static_cast<float>(calib.color.ppx);
  cppy_ = static_cast<float>(calib.color.ppy);
  for (int i = 0; i < 5; ++i) k_[i] = static_cast<float>(calib.color.coeffs[i]);
  // A Brown-Conrady model with all-zero coefficients is a pinhole (D435 depth streams
  // report BrownConrady with zeros; D435.md sec. 6).
  bool depthZero = true;
  for (double c : calib.depth.coeffs) depthZero = depthZero && c == 0;
  depthPinhole_ = calib.depth.model == DistortionModel::None || depthZero;
  colorPinhole_ = calib.color.model == DistortionModel::None;
  // Identity only when every float coefficient is exactly 1 or +0: then each row of R p + t
  // is one coordinate plus products and a translation that are all signed zeros. For a
  // finite coordinate c that sum is c when c != 0 and +0 when c is a zero (the last term,
  // t = +0, turns -0 into +0), which is exactly c + 0.0f.
  identityExtrinsics_ = true;
  for (int i = 0; i < 9; ++i) {
    const float want = (i % 4 == 0) ? 1.0f : 0.0f;
    identityExtrinsics_ = identityExtrinsics_ && r_[i] == want && !std::signbit(r_[i]);
  }
  for (int i = 0; i < 3; ++i) identityExtrinsics_ = identityExtrinsics_ && t_[i] == 0 && !std::signbit(t_[i]);
  colTerm_.clear();
  rowTerm_.clear();
  if (depthPinhole_) {
    // The same expressions as deprojectDepth's, evaluated once per column and row.
    for (int u = 0; u < calib.depth.width; ++u) colTerm_.push_back((static_cast<float>(u) - dppx_) / dfx_);
    for (int v = 0; v < calib.depth.height; ++v) rowTerm_.push_back((static_cast<float>(v) - dppy_) / dfy_);
  }
}

Point3f DepthRegistration::deprojectDepth(int u, int v, std::uint16_t raw) const {
  const float z = static_cast<float>(raw) * scale_;
  if (depthPinhole_)
    return Point3f{(static_cast<float>(u) - dppx_) / dfx_ * z, (static_cast<float>(v) - dppy_) / dfy_ * z, z};
  const Eigen::Vector3f p = deprojectPixel(calib_.depth, static_cast<float>(u), static_cast<float>(v), z);
  return Point3f{p.x(), p.y(), p.z()};
}

void DepthRegistration::depthPointToColor(const Point3f& p, float* cu, float* cv) const {
  // Step 1: into the colour frame (R p + t); step 2: project (ColorProjection).
  float x = 0, y = 0, z = 0;
  RigidTransform{{r_[0], r_[1], r_[2], r_[3], r_[4], r_[5], r_[6], r_[7], r_[8]}, {t_[0], t_[1], t_[2]}}.apply(
      p, &x, &y, &z);
  const ColorProjection proj{cfx_, cfy_, cppx_, cppy_, {k_[0], k_[1], k_[2], k_[3], k_[4]}, colorPinhole_};
  proj.apply(x, y, z, cu, cv);
}

void DepthRegistration::depthPointsToColor(const Point3f* p, int count, float* cu, float* cv) const {
  // depthPointToColor's two steps on four points at once (coefficients in every lane, as in
  // mapRow); a point behind the colour camera projects with z = 1 and then takes apply()'s NaN.
  const RigidTransformT<Float4> rt4{{splat(r_[0]), splat(r_[1]), splat(r_[2]), splat(r_[3]), splat(r_[4]),
                                     splat(r_[5]), splat(r_[6]), splat(r_[7]), splat(r_[8])},
                                    {splat(t_[0]), splat(t_[1]), splat(t_[2])}};
  const ColorProjectionT<Float4> proj4{splat(cfx_), splat(cfy_), splat(cppx_), splat(cppy_),
                                       {splat(k_[0]), splat(k_[1]), splat(k_[2]), splat(k_[3]), splat(k_[4])},
                                       colorPinhole_};
  int k = 0;
  for (; k + 4 <= count; k += 4) {
    const Float4 px{p[k].x, p[k + 1].x, p[k + 2].x, p[k + 3].x};
    const Float4 py{p[k].y, p[k + 1].y, p[k + 2].y, p[k + 3].y};
    const Float4 pz{p[k].z, p[k + 1].z, p[k + 2].z, p[k + 3].z};
    Float4 x, y, z;
    rt4.apply(px, py, pz, &x, &y, &z);
    const Int4 front = z > 0.0f;
    Float4 u4, v4;
    proj4.project(x, y, select(front, z, splat(1.0f)), &u4, &v4);
    const Float4 nan4 = splat(std::nanf(""));
    u4 = select(front, u4, nan4);
    v4 = select(front, v4, nan4);
    std::memcpy(cu + k, &u4, sizeof u4);
    std::memcpy(cv + k, &v4, sizeof v4);
  }
  for (; k < count; ++k) depthPointToColor(p[k], &cu[k], &cv[k]);
}

void DepthRegistration::deprojectRow(const std::uint16_t* row, int v, int u0, int stride, int count,
                                     Point3f* pts) const {
  if (!depthPinhole_ || colTerm_.empty()) {
    for (int k = 0; k < count; ++k) {
      const int u = u0 + k * stride;
      if (row[u] != 0) pts[k] = deprojectDepth(u, v, row[u]);
    }
    return;
  }
  const float scale = scale_, rowTerm = rowTerm_[static_cast<std::size_t>(v)];
  const float* colTerm = colTerm_.data();
  for (int k = 0; k < count; ++k) {
    const int u = u0 + k * stride;
    if (row[u] == 0) continue;
    const float z = static_cast<float>(row[u]) * scale;
    pts[k] = Point3f{colTerm[u] * z, rowTerm * z, z};
  }
}

std::size_t DepthRegistration::deprojectRowInRange(const std::uint16_t* row, int v, int u0, int stride, int count,
                                                   float maxZ, Point3f* out, std::size_t cap) const {
  std::size_t n = 0;
  if (!depthPinhole_ || colTerm_.empty()) {
    for (int k = 0; k < count && n < cap; ++k) {
      const int u = u0 + k * stride;
      if (row[u] == 0) continue;
      const Point3f p = deprojectDepth(u, v, row[u]);
      if (p.z > 0 && p.z <= maxZ) out[n++] = p;
    }
    return n;
  }
  // deprojectRow's expressions, with the range test and the compaction in the same loop
  // (locals: the float stores may alias the members as far as the compiler knows).
  const float scale = scale_, rowTerm = rowTerm_[static_cast<std::size_t>(v)];
  const float* const colTerm = colTerm_.data();
  for (int k = 0, u = u0; k < count; ++k, u += stride) {
    const std::uint16_t raw = row[u];
    if (raw == 0) continue;
    const float z = static_cast<float>(raw) * scale;
    if (!(z > 0) || z > maxZ) continue;
    if (n == cap) break;
    out[n++] = Point3f{colTerm[u] * z, rowTerm * z, z};
  }
  return n;
}

void DepthRegistration::columnTerms(int u0, int stride, int count, float* cols) const {
  if (!depthPinhole_ || colTerm_.empty()) return;
  for (int k = 0; k < count; ++k) cols[k] = colTerm_[static_cast<std::size_t>(u0 + k * stride)];
}

void DepthRegistration::mapRow(const std::uint16_t* row, int v, int u0, int stride, int count,
                               const RowOut& out, const float* cols) const {
  float* const ox = out.x;
  float* const oy = out.y;
  float* const oz = out.z;
  float* const cu = out.cu;
  float* const cv = out.cv;
  if (!depthPinhole_ || colTerm_.empty()) {
    for (int k = 0; k < count; ++k) {
      const int u = u0 + k * stride;
      if (row[u] == 0) continue;
      const Point3f p = deprojectDepth(u, v, row[u]);
      ox[k] = p.x;
      oy[k] = p.y;
      oz[k] = p.z;
      depthPointToColor(p, &cu[k], &cv[k]);
    }
    return;
  }
  // Local copies: the outputs are floats, which the compiler must assume may alias the
  // members, so without them every coefficient would be reloaded for every pixel.
  const ColorProjection proj{cfx_, cfy_, cppx_, cppy_, {k_[0], k_[1], k_[2], k_[3], k_[4]}, colorPinhole_};
  const ColorProjectionT<Float4> proj4{splat(cfx_), splat(cfy_), splat(cppx_), splat(cppy_),
                                       {splat(k_[0]), splat(k_[1]), splat(k_[2]), splat(k_[3]), splat(k_[4])},
                                       colorPinhole_};
  const float scale = scale_, rowTerm = rowTerm_[static_cast<std::size_t>(v)];
  const float* colTerm = colTerm_.data();
  // One loop for both extrinsics; `toColor` moves a depth point (one float or four) into
  // the colour frame. Four pixels a step: their raw values and column terms are gathered,
  // the arithmetic runs on Float4, and each lane of non-zero depth is stored; lanes of zero
  // depth take z = 1 in the projection (never stored) so that no lane divides by zero. The
  // remaining pixels take the scalar path, the same operations one float at a time.
  // `columnsGiven` (known at compile time): a strided row with the grid's column terms, the
  // case of every ROI grid, gets a loop of its own without the per-step tests of the others.
  auto mapAll = [&](auto toColor4, auto toColor, auto columnsGiven) {
    constexpr bool kColumnsGiven = decltype(columnsGiven)::value;
    int k = 0;
    for (; k + 4 <= count; k += 4) {
      const int uk = u0 + k * stride;
      UInt16x4 raw;
      Float4 col;
      if constexpr (kColumnsGiven) {
        for (int i = 0; i < 4; ++i) raw[i] = row[uk + i * stride];
        std::memcpy(&col, cols + k, sizeof col);
      } else if (stride == 1) {
        std::memcpy(&raw, row + uk, sizeof raw);
        std::memcpy(&col, colTerm + uk, sizeof col);
      } else if (cols != nullptr) {
        for (int i = 0; i < 4; ++i) raw[i] = row[uk + i * stride];
        std::memcpy(&col, cols + k, sizeof col);  // the same values, gathered once per grid
      } else {
        for (int i = 0; i < 4; ++i) {
          raw[i] = row[uk + i * stride];
          col[i] = colTerm[uk + i * stride];
        }
      }
      std::uint64_t rawBits = 0;
      std::memcpy(&rawBits, &raw, sizeof rawBits);
      if (rawBits == 0) continue;
      // Widened to 32-bit lanes first: the conversion is then one vector instruction (a
      // 16-bit value converts to float exactly either way).
      const Float4 z = __builtin_convertvector(__builtin_convertvector(raw, Int4), Float4) * scale;
      const Float4 px = col * z, py = rowTerm * z;
      Float4 x, y, zc;
      toColor4(px, py, z, &x, &y, &zc);
      // Lanes behind the colour camera (or of zero depth) project with z = 1 and then take
      // ColorProjection::apply's NaN.
      const Int4 front = zc > 0.0f;
      const Float4 zSafe = select(front, zc, Float4{1.0f, 1.0f, 1.0f, 1.0f});
      Float4 u4, v4;
      proj4.project(x, y, zSafe, &u4, &v4);
      const Float4 nan4 = Float4{0, 0, 0, 0} + std::nanf("");
      u4 = select(front, u4, nan4);
      v4 = select(front, v4, nan4);
      // No lane of zero depth (the classic has-zero-lane test on the four 16-bit values: a
      // lane's top bit survives the subtraction and the mask only where the lane was 0).
      if (((rawBits - 0x0001000100010001ull) & ~rawBits & 0x8000800080008000ull) == 0) {
        std::memcpy(cu + k, &u4, sizeof u4);
        std::memcpy(cv + k, &v4, sizeof v4);
        std::memcpy(ox + k, &px, sizeof px);
        std::memcpy(oy + k, &py, sizeof py);
        std::memcpy(oz + k, &z, sizeof z);
        continue;
      }
      for (int i = 0; i < 4; ++i) {
        if (raw[i] == 0) continue;
        ox[k + i] = px[i];
        oy[k + i] = py[i];
        oz[k + i] = z[i];
        cu[k + i] = u4[i];
        cv[k + i] = v4[i];
      }
    }
    for (; k < count; ++k) {
      const int u = u0 + k * stride;
      if (row[u] == 0) continue;
      const float z = static_cast<float>(row[u]) * scale;
      const Point3f p{colTerm[u] * z, rowTerm * z, z};
      ox[k] = p.x;
      oy[k] = p.y;
      oz[k] = p.z;
      float x = 0, y = 0, zc = 0;
      toColor(p.x, p.y, p.z, &x, &y, &zc);
      proj.apply(x, y, zc, &cu[k], &cv[k]);
    }
  };
  if (identityExtrinsics_) {
    // R p + t for R = I, t = +0, exactly (see configure; deprojected points are finite).
    const auto identity = [](auto px, auto py, auto pz, auto* x, auto* y, auto* zc) {
      *x = px + 0.0f;
      *y = py + 0.0f;
      *zc = pz + 0.0f;
    };
    if (stride != 1 && cols != nullptr) {
      mapAll(identity, identity, std::true_type{});
    } else {
      mapAll(identity, identity, std::false_type{});
    }
    return;
  }
  const RigidTransform rt{{r_[0], r_[1], r_[2], r_[3], r_[4], r_[5], r_[6], r_[7], r_[8]}, {t_[0], t_[1], t_[2]}};
  const RigidTransformT<Float4> rt4{{splat(r_[0]), splat(r_[1]), splat(r_[2]), splat(r_[3]), splat(r_[4]),
                                     splat(r_[5]), splat(r_[6]), splat(r_[7]), splat(r_[8])},
                                    {splat(t_[0]), splat(t_[1]), splat(t_[2])}};
  const auto rigid4 = [&rt4](Float4 px, Float4 py, Float4 pz, Float4* x, Float4* y, Float4* zc) {
    rt4.apply(px, py, pz, x, y, zc);
  };
  const auto rigid = [&rt](float px, float py, float pz, float* x, float* y, float* zc) {
    rt.apply(px, py, pz, x, y, zc);
  };
  if (stride != 1 && cols != nullptr) {
    mapAll(rigid4, rigid, std::true_type{});
  } else {
    mapAll(rigid4, rigid, std::false_type{});
  }
}

// Only on the set-up-like path (a dozen corners per ROI), so the double-precision
// calibration functions of camera.h are used as they are.
void DepthRegistration::colorPixelToDepth(float u, float v, float zColor, float* du, float* dv) const {
  // Undistort through the colour model, lift to 3-D, then into the depth image.
  colorPointToDepth(deprojectPixel(calib_.color, u, v, zColor), du, dv);
}

void DepthRegistration::colorPointToDepth(const Eigen::Vector3f& c, float* du, float* dv) const {
  const Eigen::Vector2f px = projectPoint(calib_.depth, transformPoint(colorToDepth_, c));
  *du = px.x();
  *dv = px.y();
}

PixelBox DepthRegistration::colorRoiToDepthBox(const int roi[4], float zMinM, float zMaxM) const {
  // Step 1: a colour pixel is a ray; in depth it is a segment between the images of its
  // nearest and farthest scene points. The union of the segments of the box's corners and
  // edge midpoints bounds the depth pixels that can see the box.
  PixelBox out;
  if (roi[2] < roi[0] || roi[3] < roi[1]) return out;
  // Pixel edges (-0.5 .. +0.5 around centres) so a one-pixel ROI still maps to an area.
  const float xs[3] = {static_cast<float>(roi[0]) - 0.5f, 0.5f * static_cast<float>(roi[0] + roi[2]),
                       static_cast<float>(roi[2]) + 0.5f};
  const float ys[3] = {static_cast<float>(roi[1]) - 0.5f, 0.5f * static_cast<float>(roi[1] + roi[3]),
                       static_cast<float>(roi[3]) + 0.5f};
  const float zs[2] = {zMinM > 0.05f ? zMinM : 0.05f, zMaxM};
  float minU = 1e9f, minV = 1e9f, maxU = -1e9f, maxV = -1e9f;
  bool any = false;
  // colorPixelToDepth per point and depth, with each pixel's undistorted ray found once:
  // deprojectPixel(u, v, z) is that ray's (x z, y z, z), so the points are the same bits.
  for (float y : ys) {
    for (float x : xs) {
      const Eigen::Vector3f ray = deprojectPixel(calib_.color, x, y, 1.0f);
      for (float z : zs) {
        float du = 0, dv = 0;
        colorPointToDepth(Eigen::Vector3f(ray.x() * z, ray.y() * z, z), &du, &dv);
        if (!std::isfinite(du) || !std::isfinite(dv)) continue;
        any = true;
        minU = du < minU ? du : minU;
        maxU = du > maxU ? du : maxU;
        minV = dv < minV ? dv : minV;
        maxV = dv > maxV ? dv : maxV;
      }
    }
  }
  if (!any) return out;
  // Step 2: clip to the depth image; a box entirely outside stays empty.
  const float w = static_cast<float>(calib_.depth.width - 1), h = static_cast<float>(calib_.depth.height - 1);
  // One pixel of slack for distortion between the sampled edge points.
  minU = std::floor(minU - 1.0f);
  minV = std::floor(minV - 1.0f);
  maxU = std::ceil(maxU + 1.0f);
  maxV = std::ceil(maxV + 1.0f);
  if (maxU < 0 || maxV < 0 || minU > w || minV > h) return out;
  out.x0 = static_cast<int>(minU < 0 ? 0 : minU);
  out.y0 = static_cast<int>(minV < 0 ? 0 : minV);
  out.x1 = static_cast<int>(maxU > w ? w : maxU);
  out.y1 = static_cast<int>(maxV > h ? h : maxV);
  return out;
}

}  // namespace cuboid
