// SPDX-License-Identifier: MIT
// SceneGenerator: lays out a random brick scene per frame and ray-casts the D435 colour and depth images.
#include "synth/scene_generator.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "synth/prng.h"
#include "synth/raycast.h"

namespace cuboid::synth {
namespace {

using Matrix3d = Mat3;
using Vector3d = Vec3;

constexpr double kPi = 3.14159265358979323846;
// Stereo baseline of the D435, 49.86 mm on the unit of ../shared/D435.md sec. 6; the right
// imager sits at +x of the depth (left imager) frame (depth->IR2 t = (-49.86, 0, 0) mm).
constexpr double kBaselineM = 0.04986;
// Nearest valid depth at 848x480, about 0.17 m (D435.md sec. 3, MinZ).
constexpr double kMinRangeM = 0.17;
// Beyond this the D435's depth is useless (D435.md sec. 3: ~10 m nominal maximum).
constexpr double kMaxRangeM = 10.0;
// Magnet plate on the top face centre: 0.15 m along the brick, a little under the width
// (the thesis's bricks, a darker shade of the brick), or the whole width in white (some
// teams' models, ../shared/BRICKS.md), which cuts the top's colour in two.
constexpr double kMagnetHalfLengthM = 0.075, kMagnetHalfWidthM = 0.07;

// Everything a frame holds lives in fixed arrays inside Scene (kMaxBoxes, kMaxPatches): a
// frame's set-up never touches the heap, and a spec asking for more simply gets fewer.
enum class BoxKind : std::uint8_t { Brick, WrongBox };

struct SceneBox {
  OrientedBox box;
  Vector3d albedo{0.5, 0.5, 0.5};
  BoxKind kind = BoxKind::Brick;
  int classId = -1;
  int level = 1;
  bool magnet = false;
  bool whitePlate = false;  ///< the magnet plate is white and spans the whole width
  bool covered = false;  ///< something is stacked on it
  int onTopOf = -1;
  // Bounds of the box's projection in each camera's normalised image plane (x/z, y/z):
  // 0 = depth camera, 1 = colour camera, 2 = right imager. Used to skip rays early.
  double boundMin[3][2] = {}, boundMax[3][2] = {};
  bool boundAll[3] = {true, true, true};
};

struct Patch {
  OrientedBox rect;  ///< only centre, yaw and half.x/half.y are used (flat on z = 0)
  bool grass = false;
  Vector3d albedo{0.5, 0.5, 0.5};
};

/// A camera: camera-to-world rotation and the centre in the world.
struct Pose {
  Matrix3d camToWorld = Matrix3d::Identity();
  Vector3d origin{0, 0, 0};
  Vector3d toCamera(const Vector3d& world) const { return camToWorld.transpose() * (world - origin); }
};

struct Lighting {
  Vector3d sun{0, 0, 1};
  double ambient = 0.5;
  double topLight = 1.0;  ///< light on an up-facing unshadowed face, to normalise to 1
  bool shadows = false;
  double exposure = 1.0;
  double gradient = 0.0, gradX = 1.0, gradY = 0.0;
  double gain[3] = {1, 1, 1};  ///< white balance
};

struct Scene {
  Pose depthCam, colorCam, rightCam;
  Ground ground = Ground::Concrete;
  std::uint64_t textureSalt = 0;
  Lighting light;
  SceneBox boxes[kMaxBoxes];
  int boxCount = 0;
  Patch patches[kMaxPatches];
  int patchCount = 0;
  double tiltRad = 0, altitudeM = 0;
};

struct Hit {
  int box = -1;      ///< index of the box, or -1 for the ground, -2 for nothing
  double t = 0;
  BoxFace face = BoxFace::Top;
};

// Albedos (linear 0..1 RGB) per class name. Chosen so that lit, noisy pixels fall inside
// the default HSV boxes of Config::defaults() (red hue ~0, green ~63, blue ~113, orange
// ~15 on OpenCV's 0..180 scale) with margin for white balance and the light gradient.
Vector3d classAlbedo(const std::string& name) {
  if (name == "red") return {0.80, 0.10, 0.10};
  if (name == "green") return {0.15, 0.62, 0.20};
  if (name == "blue") return {0.10, 0.25, 0.80};
  if (name == "orange") return {0.95, 0.50, 0.08};
  return {0.60, 0.60, 0.60};
}

std::uint64_t mixKey(std::uint64_t a, std::uint64_t b) { return hash64(a * 0x9E3779B97F4A7C15ull ^ hash64(b)); }

/// Value noise in [0, 1): a hashed lattice with `cellM` spacing, smoothstep-interpolated.
// Textures are functions of the world position, not of the pixel, so the colour camera's
// four subsamples and neighbouring frames see consistent ground, and no texture memory is
// needed. The lattice value is an integer hash: the same on every platform.
double valueNoise(double x, double y, double cellM, std::uint64_t salt) {
  const double fx = x / cellM, fy = y / cellM;
  const double flx = std::floor(fx), fly = std::floor(fy);
  const double tx = fx - flx, ty = fy - fly;
  const auto ix = static_cast<std::int64_t>(flx), iy = static_cast<std::int64_t>(fly);
  auto lattice = [salt](std::int64_t i, std::int64_t j) {
    const std::uint64_t key = static_cast<std::uint64_t>(i) * 0xD6E8FEB86659FD93ull ^
                              static_cast<std::uint64_t>(j) * 0xC2B2AE3D27D4EB4Full ^ salt;
    return static_cast<double>(hash64(key) >> 11) * 0x1.0p-53;
  };
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const double a = lattice(ix, iy), b = lattice(ix + 1, iy), c = lattice(ix, iy + 1), d = lattice(ix + 1, iy + 1);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

/// Ground material colour at a world point (before lighting).
Vector3d groundAlbedo(Ground ground, double x, double y, std::uint64_t salt) {
  switch (ground) {
    case Ground::Concrete: {
      // Slabs of slowly varying grey with fine aggregate speckle.
      const double low = valueNoise(x, y, 0.6, salt) - 0.5;
      const double fine = valueNoise(x, y, 0.012, salt + 1) - 0.5;
      const double g = 0.55 + 0.10 * low + 0.10 * fine;
      return {g, g, g * 0.97};
    }
    case Ground::Sand: {
      const double low = valueNoise(x, y, 0.8, salt) - 0.5;
      const double grain = valueNoise(x, y, 0.006, salt + 1) - 0.5;
      const double k = 1.0 + 0.16 * low + 0.10 * grain;
      return {0.74 * k, 0.64 * k, 0.47 * k};
    }
    case Ground::Grass:
      break;
  }
  // Grass: blades at ~1 cm with strong brightness changes, dry (yellowish) areas at
  // ~0.5 m. Its hue is inside the default green box: a true colour distractor.
  const double blade = valueNoise(x, y, 0.010, salt + 2);
  const double blade2 = valueNoise(x * 1.7 + 0.3, y * 0.6, 0.008, salt + 3);
  const double dry = valueNoise(x, y, 0.5, salt + 4);
  const double k = 0.55 + 0.9 * (0.6 * blade + 0.4 * blade2);
  const double m = 0.35 * dry;
  return {(0.18 * (1 - m) + 0.42 * m) * k, (0.42 * (1 - m) + 0.44 * m) * k, (0.10 * (1 - m) + 0.16 * m) * k};
}

/// Rotation about an axis through the origin (Rodrigues), with the platform-stable sinCos.
// R = I + sin(a) K + (1 - cos(a)) K^2 with K the cross-product matrix of the unit axis.
Matrix3d axisRotation(const Vector3d& axis, double angleRad) {
  double s, c;
  sinCos(angleRad, &s, &c);
  const Vector3d a = axis.normalized();
  const Matrix3d k(0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0);
  return Matrix3d::Identity() + s * k + (1 - c) * k * k;
}

/// Pixel -> undistorted normalised coordinates (x/z, y/z), inverting Brown-Conrady by
/// fixed-point iteration in double (the same forward model as cuboid::projectPoint).
void pixelToNormalized(const Intrinsics& in, double u, double v, double* xn, double* yn) {
  double x = (u - in.ppx) / in.fx, y = (v - in.ppy) / in.fy;
  if (in.model == DistortionModel::BrownConrady) {
    const double k1 = in.coeffs[0], k2 = in.coeffs[1], p1 = in.coeffs[2], p2 = in.coeffs[3], k3 = in.coeffs[4];
    const double xd = x, yd = y;
    for (int i = 0; i < 20; ++i) {
      const double r2 = x * x + y * y;
      const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
      const double dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
      const double dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
      x = (xd - dx) / radial;
      y = (yd - dy) / radial;
    }
  }
  *xn = x;
  *yn = y;
}

/// Camera-frame point -> pixel, Brown-Conrady forward when the model asks for it.
bool projectToPixel(const Intrinsics& in, const Vector3d& p, double* u, double* v) {
  if (!(p.z() > 1e-6)) return false;
  double x = p.x() / p.z(), y = p.y() / p.z();
  if (in.model == DistortionModel::BrownConrady) {
    const double k1 = in.coeffs[0], k2 = in.coeffs[1], p1 = in.coeffs[2], p2 = in.coeffs[3], k3 = in.coeffs[4];
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    x = xd;
    y = yd;
  }
  *u = x * in.fx + in.ppx;
  *v = y * in.fy + in.ppy;
  return true;
}

// Pixel centres are integers, so the image spans [0, w-1] x [0, h-1] in centre
// coordinates; a margin keeps points that far from the edge.
bool insideImage(const Intrinsics& in, double u, double v, double marginPx) {
  return u >= marginPx && v >= marginPx && u <= in.width - 1 - marginPx && v <= in.height - 1 - marginPx;
}

/// Nearest hit of a ray among the boxes (and the ground when `withGround`). `cam` selects
/// the projection bounds used to skip boxes (-1: test all); (xn, yn) is the ray's
/// normalised coordinate in that camera. Hits must lie in (tMin, tMax).
Hit traceRay(const Scene& scene, const Ray& ray, int cam, double xn, double yn, double tMin, double tMax,
             bool withGround, int skipBox) {
  Hit best;
  best.box = -2;
  best.t = tMax;
  if (withGround) {
    const double tg = intersectGround(ray);
    if (tg > tMin && tg < best.t) {
      best.box = -1;
      best.t = tg;
      best.face = BoxFace::Top;
    }
  }
  for (int i = 0; i < scene.boxCount; ++i) {
    if (i == skipBox) continue;
    const SceneBox& b = scene.boxes[i];
    if (cam >= 0 && !b.boundAll[cam] &&
        (xn < b.boundMin[cam][0] || xn > b.boundMax[cam][0] || yn < b.boundMin[cam][1] || yn > b.boundMax[cam][1]))
      continue;
    if (cam < 0) {
      // No camera bounds (shadow and visibility rays): reject by the bounding sphere.
      const Vector3d oc = b.box.center - ray.origin;
      const double r2 = b.box.half.squaredNorm();
      if (oc.cross(ray.dir).squaredNorm() > r2 * ray.dir.squaredNorm()) continue;
    }
    const BoxHit h = intersectBox(b.box, ray, tMin);
    if (h.hit && h.t < best.t) {
      best.box = i;
      best.t = h.t;
      best.face = h.face;
    }
  }
  return best;
}

// A box's image is the convex hull of its eight projected corners (all in front of the
// camera), so their min/max is a conservative screen-space bound. Most rays then skip most
// boxes with four comparisons; this is what keeps a frame at a few hundred milliseconds.
void computeBounds(Scene& scene, SceneBox& b) {
  const Pose* poses[3] = {&scene.depthCam, &scene.colorCam, &scene.rightCam};
  for (int cam = 0; cam < 3; ++cam) {
    b.boundAll[cam] = false;
    b.boundMin[cam][0] = b.boundMin[cam][1] = 1e300;
    b.boundMax[cam][0] = b.boundMax[cam][1] = -1e300;
    for (int corner = 0; corner < 8; ++corner) {
      const Vector3d local{(corner & 1) ? b.box.half.x() : -b.box.half.x(), (corner & 2) ? b.box.half.y() : -b.box.half.y(),
                           (corner & 4) ? b.box.half.z() : -b.box.half.z()};
      const Vector3d p = poses[cam]->toCamera(b.box.toWorld(local));
      // A corner near or behind the camera plane: the projection is unbounded.
      if (p.z() < 1e-3) {
        b.boundAll[cam] = true;
        break;
      }
      const double x = p.x() / p.z(), y = p.y() / p.z();
      b.boundMin[cam][0] = std::min(b.boundMin[cam][0], x);
      b.boundMin[cam][1] = std::min(b.boundMin[cam][1], y);
      b.boundMax[cam][0] = std::max(b.boundMax[cam][0], x);
      b.boundMax[cam][1] = std::max(b.boundMax[cam][1], y);
    }
    // Grow by a small epsilon so rays grazing an edge are still tested.
    b.boundMin[cam][0] -= 1e-6, b.boundMin[cam][1] -= 1e-6, b.boundMax[cam][0] += 1e-6, b.boundMax[cam][1] += 1e-6;
  }
}

/// Where the colour camera's ray through pixel (u, v) meets the ground (z = 0).
bool groundUnderPixel(const Scene& scene, const Intrinsics& color, double u, double v, Vector3d* out) {
  double xn, yn;
  pixelToNormalized(color, u, v, &xn, &yn);
  const Ray ray{scene.colorCam.origin, scene.colorCam.camToWorld * Vector3d(xn, yn, 1)};
  const double t = intersectGround(ray);
  if (t <= 0) return false;
  *out = ray.origin + t * ray.dir;
  return true;
}

/// Counts the box's top corners inside the colour image (with a margin).
int topCornersInColor(const Scene& scene, const Intrinsics& color, const OrientedBox& box, double marginPx) {
  int inside = 0;
  for (int corner = 0; corner < 4; ++corner) {
    const Vector3d local{(corner & 1) ? box.half.x() : -box.half.x(), (corner & 2) ? box.half.y() : -box.half.y(), box.half.z()};
    double u, v;
    if (projectToPixel(color, scene.colorCam.toCamera(box.toWorld(local)), &u, &v) && insideImage(color, u, v, marginPx))
      ++inside;
  }
  return inside;
}

// Only ground-level boxes occupy the ground; a stacked brick lies within its base's
// footprint and is handled by the stacking rule.
bool overlapsAny(const Scene& scene, const OrientedBox& box, double marginM, int ignore) {
  for (int i = 0; i < scene.boxCount; ++i) {
    if (i == ignore || scene.boxes[i].level != 1) continue;
    if (footprintsOverlap(scene.boxes[i].box, box, marginM)) return true;
  }
  return false;
}

OrientedBox makeBoxCs(double x, double y, double baseZ, double cosYaw, double sinYaw, double lengthM, double widthM,
                      double heightM) {
  OrientedBox b;
  b.cosYaw = cosYaw;
  b.sinYaw = sinYaw;
  b.half = Vector3d(lengthM / 2, widthM / 2, heightM / 2);
  b.center = Vector3d(x, y, baseZ + heightM / 2);
  return b;
}

OrientedBox makeBox(double x, double y, double baseZ, double yawRad, double lengthM, double widthM, double heightM) {
  double s, c;
  sinCos(yawRad, &s, &c);
  return makeBoxCs(x, y, baseZ, c, s, lengthM, widthM, heightM);
}

}  // namespace

SceneGenerator::SceneGenerator(const SceneSpec& spec, std::uint64_t seed, const Config& config)
    : spec_(spec), seed_(seed), config_(config), calib_(d435Calibration(spec.colorDistortion)),
      noiseField_(static_cast<std::size_t>(kDepthWidth) * kDepthHeight, 0.0f),
      colorRays_(static_cast<std::size_t>(kColorWidth) * kColorHeight * 8, 0.0) {
  // Subsample (2u + i, 2v + j) sits at pixel (u - 0.25 + 0.5 i, v - 0.25 + 0.5 j).
  std::size_t k = 0;
  for (int sv = 0; sv < 2 * kColorHeight; ++sv) {
    for (int su = 0; su < 2 * kColorWidth; ++su) {
      pixelToNormalized(calib_.color, su * 0.5 - 0.25, sv * 0.5 - 0.25, &colorRays_[k], &colorRays_[k + 1]);
      k += 2;
    }
  }
}

double SceneGenerator::depthNoiseRmsM(double zM) const {
  // RMS = z^2 * subpixel / (f * B) (D435.md sec. 6): 15.3 mm at 2 m for 0.08 px.
  return zM * zM * spec_.subpixel / (calib_.depth.fx * kBaselineM);
}

Status SceneGenerator::render(std::uint32_t frameIndex, const ImageView<Rgb8>& color, const ImageView<std::uint16_t>& depth,
                              io::TruthFrame& truth, SceneInfo* info) {
  if (color.empty() || color.width != kColorWidth || color.height != kColorHeight)
    return Status::error(Errc::InvalidArgument, "synth: colour image is %dx%d, must be %dx%d", color.width, color.height,
                         kColorWidth, kColorHeight);
  if (depth.empty() || depth.width != kDepthWidth || depth.height != kDepthHeight)
    return Status::error(Errc::InvalidArgument, "synth: depth image is %dx%d, must be %dx%d", depth.width, depth.height,
                         kDepthWidth, kDepthHeight);
  const Intrinsics& din = calib_.depth;
  const Intrinsics& cin = calib_.color;
  // Separate streams for layout, depth noise and colour noise, so that changing one
  // effect does not reshuffle the others.
  Rng rng(mixKey(seed_, (static_cast<std::uint64_t>(frameIndex) << 2) | 1));
  Rng depthRng(mixKey(seed_, (static_cast<std::uint64_t>(frameIndex) << 2) | 2));
  Rng colorRng(mixKey(seed_, (static_cast<std::uint64_t>(frameIndex) << 2) | 3));
  Scene scene;

  // Step 1: the drone. Camera-to-world = yaw about world z * nadir * tilt about the camera
  // x axis (the view looks ahead of the drone) * roll about the optical axis.
  scene.altitudeM = rng.uniform(spec_.minAltitudeM, spec_.maxAltitudeM);
  scene.tiltRad = rng.uniform(spec_.minTiltRad, spec_.maxTiltRad);
  const double rollRad = rng.uniform(-spec_.maxRollRad, spec_.maxRollRad);
  const double yawRad = rng.uniform(-kPi, kPi);
  const Matrix3d nadir(1, 0, 0, 0, -1, 0, 0, 0, -1);
  scene.depthCam.camToWorld = axisRotation(Vector3d::UnitZ(), yawRad) * nadir * axisRotation(Vector3d::UnitX(), scene.tiltRad) *
                              axisRotation(Vector3d::UnitZ(), rollRad);
  scene.depthCam.origin = Vector3d(0, 0, scene.altitudeM);
  // p_colour = R p_depth + t, so the colour camera's axes are R_wd R^T and its centre is
  // the depth-frame point -R^T t.
  const Matrix3d r = Matrix3d::fromRowMajor(calib_.depthToColor.rotation);
  const Vector3d t(calib_.depthToColor.translation[0], calib_.depthToColor.translation[1], calib_.depthToColor.translation[2]);
  scene.colorCam.camToWorld = scene.depthCam.camToWorld * r.transpose();
  scene.colorCam.origin = scene.depthCam.origin + scene.depthCam.camToWorld * (-(r.transpose() * t));
  scene.rightCam.camToWorld = scene.depthCam.camToWorld;
  scene.rightCam.origin = scene.depthCam.origin + scene.depthCam.camToWorld * Vector3d(kBaselineM, 0, 0);

  // Step 2: ground and light. The sun is 35-80 deg high; lighting is normalised so an
  // unshadowed up-facing face gets exactly the exposure.
  {
    int allowed[3], n = 0;
    for (int g = 0; g < 3; ++g)
      if (spec_.groundMask & (1u << g)) allowed[n++] = g;
    scene.ground = n == 0 ? Ground::Concrete : static_cast<Ground>(allowed[rng.uniformInt(0, n - 1)]);
  }
  scene.textureSalt = rng.next();
  Lighting& light = scene.light;
  {
    double se, ce, sa, ca;
    sinCos(rng.uniform(35, 80) * kPi / 180, &se, &ce);
    sinCos(rng.uniform(-kPi, kPi), &sa, &ca);
    light.sun = Vector3d(ce * ca, ce * sa, se);
    light.ambient = rng.uniform(0.45, 0.6);
    light.topLight = light.ambient + (1 - light.ambient) * se;
    light.shadows = rng.chance(spec_.shadowProb);
    light.exposure = rng.uniform(0.9, 1.1);
    light.gradient = spec_.lightGradient * rng.uniform(0.5, 1.0);
    double gs, gc;
    sinCos(rng.uniform(-kPi, kPi), &gs, &gc);
    light.gradX = gc, light.gradY = gs;
    for (double& g : light.gain) g = 1.0 + rng.uniform(-spec_.whiteBalance, spec_.whiteBalance);
  }

  // Step 3: bricks. Each is laid free (centre under a random colour pixel), against an
  // earlier one (same yaw, 2 mm gap: "touching"), or on top of one (stacked, level 2).
  const int classCount = static_cast<int>(config_.classes.size());
  const int brickCount = classCount == 0 ? 0 : rng.uniformInt(spec_.minBricks, spec_.maxBricks);
  const int firstClass = classCount == 0 ? 0 : rng.uniformInt(0, classCount - 1);
  for (int i = 0; i < brickCount && scene.boxCount < kMaxBoxes; ++i) {
    const int classId = i < classCount ? (firstClass + i) % classCount : rng.uniformInt(0, classCount - 1);
    const BrickClass& cls = config_.classes[static_cast<std::size_t>(classId)];
    const double len = cls.lengthM, wid = cls.widthM, hgt = cls.heightM;
    // The first brick of each class goes free and fully in view, so every scene with
    // enough bricks shows each class at least once; later ones may touch, stack or be cut.
    const bool showcase = i < classCount;
    const double mode = showcase ? 2.0 : rng.uniform();
    bool placed = false;
    OrientedBox box;
    int level = 1, below = -1;
    // 3a: stacked on a level-1 brick at least as long, along its axis.
    // Stacking needs a base at least as long, so the upper brick never overhangs.
    if (mode < spec_.stackProb) {
      for (int attempt = 0; attempt < 8 && !placed; ++attempt) {
        if (scene.boxCount == 0) break;
        const int j = rng.uniformInt(0, scene.boxCount - 1);
        const SceneBox& base = scene.boxes[j];
        if (base.kind != BoxKind::Brick || base.level != 1 || base.covered || base.box.half.x() * 2 < len - 1e-9) continue;
        const double slack = base.box.half.x() - len / 2;
        const double along = rng.uniform(-slack, slack);
        box = makeBoxCs(base.box.center.x() + base.box.cosYaw * along, base.box.center.y() + base.box.sinYaw * along,
                        base.box.center.z() + base.box.half.z(), base.box.cosYaw, base.box.sinYaw, len, wid, hgt);
        level = base.level + 1;
        below = j;
        placed = true;
      }
    }
    // 3b: side by side with an earlier ground brick.
    if (!placed && mode < spec_.stackProb + spec_.touchProb) {
      for (int attempt = 0; attempt < 8 && !placed; ++attempt) {
        if (scene.boxCount == 0) break;
        const int j = rng.uniformInt(0, scene.boxCount - 1);
        const SceneBox& base = scene.boxes[j];
        if (base.kind != BoxKind::Brick || base.level != 1) continue;
        const double side = rng.chance(0.5) ? 1.0 : -1.0;
        const double offset = side * (base.box.half.y() + wid / 2 + 0.002);
        const double along = rng.uniform(-0.3, 0.3) * (base.box.half.x() * 2);
        const OrientedBox cand = makeBoxCs(base.box.center.x() - base.box.sinYaw * offset + base.box.cosYaw * along,
                                           base.box.center.y() + base.box.cosYaw * offset + base.box.sinYaw * along, 0.0,
                                           base.box.cosYaw, base.box.sinYaw, len, wid, hgt);
        if (overlapsAny(scene, cand, -0.0015, -1)) continue;
        box = cand;
        placed = true;
      }
    }
    // 3c: free, either fully in the colour image or across its border.
    // A brick too long for the view (close range) falls back to lying across the border.
    const bool wantAcross = !showcase && rng.chance(spec_.outOfViewProb);
    for (int pass = 0; pass < 2 && !placed; ++pass) {
      const bool acrossBorder = wantAcross || pass == 1;
      for (int attempt = 0; attempt < 40 && !placed; ++attempt) {
        double u, v;
        if (acrossBorder) {
          // Centre within a band around one of the four edges.
          const int edge = rng.uniformInt(0, 3);
          const double along = rng.uniform();
          const double across = rng.uniform(-0.06, 0.06);
          u = edge == 0 ? across * cin.width : edge == 1 ? (1 + across) * cin.width : along * cin.width;
          v = edge == 2 ? across * cin.height : edge == 3 ? (1 + across) * cin.height : along * cin.height;
        } else {
          u = rng.uniform(0.1, 0.9) * cin.width;
          v = rng.uniform(0.1, 0.9) * cin.height;
        }
        Vector3d g;
        if (!groundUnderPixel(scene, cin, u, v, &g)) continue;
        const OrientedBox cand = makeBox(g.x(), g.y(), 0.0, rng.uniform(-kPi, kPi), len, wid, hgt);
        const int corners = topCornersInColor(scene, cin, cand, 4.0);
        if (acrossBorder ? (corners == 4 || corners == 0) : corners != 4) continue;
        if (overlapsAny(scene, cand, 0.03, -1)) continue;
        box = cand;
        placed = true;
      }
    }
    if (!placed) continue;
    SceneBox& b = scene.boxes[scene.boxCount];
    b.box = box;
    b.kind = BoxKind::Brick;
    b.classId = classId;
    b.level = level;
    b.onTopOf = below;
    b.magnet = rng.chance(spec_.magnetProb);
    // Drawn only when the spec asks for white plates, so the other scenes keep their bytes.
    if (b.magnet && spec_.whitePlateProb > 0) b.whitePlate = rng.chance(spec_.whitePlateProb);
    const double shade = rng.uniform(0.96, 1.04);
    b.albedo = classAlbedo(cls.name) * shade;
    if (below >= 0) scene.boxes[below].covered = true;
    ++scene.boxCount;
  }

  // Step 4: distractor boxes of a brick colour but the wrong size (the brief's
  // 0.5 x 0.5 x 0.3 red box and relatives), placed in view.
  const int wrongBoxes = rng.uniformInt(spec_.minWrongBoxes, spec_.maxWrongBoxes);
  int wrongPlaced = 0;
  for (int i = 0; i < wrongBoxes && scene.boxCount < kMaxBoxes; ++i) {
    static const double kSizes[][3] = {{0.5, 0.5, 0.3}, {0.4, 0.4, 0.4}, {0.45, 0.3, 0.12}, {0.25, 0.25, 0.25}};
    const auto& size = kSizes[rng.uniformInt(0, 3)];
    const int colorOf = classCount == 0 ? -1 : rng.uniformInt(0, classCount - 1);
    for (int attempt = 0; attempt < 40; ++attempt) {
      Vector3d g;
      // One draw a statement: the order of evaluation of call arguments is unspecified.
      const double pu = rng.uniform(0.1, 0.9) * cin.width;
      const double pv = rng.uniform(0.1, 0.9) * cin.height;
      if (!groundUnderPixel(scene, cin, pu, pv, &g)) continue;
      const OrientedBox cand = makeBox(g.x(), g.y(), 0.0, rng.uniform(-kPi, kPi), size[0], size[1], size[2]);
      if (overlapsAny(scene, cand, 0.05, -1)) continue;
      SceneBox& b = scene.boxes[scene.boxCount++];
      b.box = cand;
      b.kind = BoxKind::WrongBox;
      b.albedo = colorOf < 0 ? Vector3d(0.8, 0.1, 0.1) : classAlbedo(config_.classes[static_cast<std::size_t>(colorOf)].name);
      ++wrongPlaced;
      break;
    }
  }

  // Step 5: flat ground patches: brick-coloured plates (brick-top sized, no height) kept
  // clear of the boxes, and grass patches on sand or concrete (may lie under bricks).
  const int plates = rng.uniformInt(spec_.minPlates, spec_.maxPlates);
  int platesPlaced = 0;
  for (int i = 0; i < plates && scene.patchCount < kMaxPatches; ++i) {
    const int colorOf = classCount == 0 ? -1 : rng.uniformInt(0, classCount - 1);
    const double len = colorOf < 0 ? 0.3 : static_cast<double>(config_.classes[static_cast<std::size_t>(colorOf)].lengthM) * rng.uniform(0.8, 1.2);
    const double wid = colorOf < 0 ? 0.2 : static_cast<double>(config_.classes[static_cast<std::size_t>(colorOf)].widthM) * rng.uniform(0.8, 1.2);
    for (int attempt = 0; attempt < 40; ++attempt) {
      Vector3d g;
      // One draw a statement: the order of evaluation of call arguments is unspecified.
      const double pu = rng.uniform(0.1, 0.9) * cin.width;
      const double pv = rng.uniform(0.1, 0.9) * cin.height;
      if (!groundUnderPixel(scene, cin, pu, pv, &g)) continue;
      const OrientedBox cand = makeBox(g.x(), g.y(), 0.0, rng.uniform(-kPi, kPi), len, wid, 0.01);
      if (overlapsAny(scene, cand, 0.05, -1)) continue;
      bool onPlate = false;
      for (int j = 0; j < scene.patchCount; ++j) onPlate = onPlate || footprintsOverlap(scene.patches[j].rect, cand, 0.05);
      if (onPlate) continue;
      Patch& p = scene.patches[scene.patchCount++];
      p.rect = cand;
      p.grass = false;
      p.albedo = (colorOf < 0 ? Vector3d(0.8, 0.1, 0.1) : classAlbedo(config_.classes[static_cast<std::size_t>(colorOf)].name)) *
                 rng.uniform(0.9, 1.05);
      ++platesPlaced;
      break;
    }
  }
  int grassPlaced = 0;
  if (scene.ground != Ground::Grass) {
    const int grass = rng.uniformInt(0, spec_.maxGrassPatches);
    for (int i = 0; i < grass && scene.patchCount < kMaxPatches; ++i) {
      Vector3d g;
      // One draw a statement: the order of evaluation of call arguments is unspecified.
      const double pu = rng.uniform(0.0, 1.0) * cin.width;
      const double pv = rng.uniform(0.0, 1.0) * cin.height;
      if (!groundUnderPixel(scene, cin, pu, pv, &g)) continue;
      Patch& p = scene.patches[scene.patchCount++];
      const double yaw = rng.uniform(-kPi, kPi);
      const double len = rng.uniform(0.4, 1.6);
      const double wid = rng.uniform(0.3, 1.0);
      p.rect = makeBox(g.x(), g.y(), 0.0, yaw, len, wid, 0.01);
      p.grass = true;
      ++grassPlaced;
    }
  }
  for (int i = 0; i < scene.boxCount; ++i) computeBounds(scene, scene.boxes[i]);

  // Step 6: depth. One ray per pixel centre from the left imager (the depth frame's
  // origin). A pixel is invalid when the right imager, 50 mm to the right, cannot see the
  // point: outside its image (the D435's invalid band on the left edge) or hidden behind a
  // nearer object (the occlusion band left of every near object). Then noise with RMS
  // z^2 * subpixel / (f B), partly correlated over 3x3 pixels, min range, dropouts.
  // The noise field is drawn for every pixel, hit or not, so the noise at a pixel does
  // not depend on what else is in the scene.
  for (std::size_t k = 0; k < noiseField_.size(); ++k) noiseField_[k] = static_cast<float>(depthRng.normal());
  const double wWhite = 0.6, wCorrelated = 0.8;  // 0.36 + 0.64 = unit variance
  for (int v = 0; v < kDepthHeight; ++v) {
    std::uint16_t* out = depth.row(v);
    for (int u = 0; u < kDepthWidth; ++u) {
      const double xn = (u - din.ppx) / din.fx, yn = (v - din.ppy) / din.fy;
      const Ray ray{scene.depthCam.origin, scene.depthCam.camToWorld * Vector3d(xn, yn, 1)};
      const Hit hit = traceRay(scene, ray, 0, xn, yn, 1e-9, 1e9, true, -1);
      const double white = depthRng.normal();
      out[u] = 0;
      if (hit.box == -2) continue;
      const double z = hit.t;  // the ray's depth-frame direction has z = 1
      if (z > kMaxRangeM) continue;
      // Right imager: its view of the point, the same intrinsics (rectified pair).
      const Vector3d pDepth(xn * z, yn * z, z);
      const double xr = (pDepth.x() - kBaselineM) / z;
      const double ur = xr * din.fx + din.ppx;
      if (ur < 0) continue;
      const Vector3d pWorld = ray.origin + z * ray.dir;
      // Occlusion from the right imager: anything between it and the point (t < 1).
      const Ray toPoint{scene.rightCam.origin, pWorld - scene.rightCam.origin};
      const Hit block = traceRay(scene, toPoint, 2, xr, yn, 1e-9, 1 - 1e-7, false, -1);
      if (block.box != -2) continue;
      // Correlated part: 3x3 mean of the noise field, times 3 for unit variance.
      double sum = 0;
      for (int dv = -1; dv <= 1; ++dv) {
        const int vv = std::clamp(v + dv, 0, kDepthHeight - 1);
        for (int du = -1; du <= 1; ++du) {
          const int uu = std::clamp(u + du, 0, kDepthWidth - 1);
          sum += static_cast<double>(noiseField_[static_cast<std::size_t>(vv) * kDepthWidth + static_cast<std::size_t>(uu)]);
        }
      }
      const double n = wWhite * white + wCorrelated * (sum / 3.0);
      const double zNoisy = z + depthNoiseRmsM(z) * n;
      if (zNoisy < kMinRangeM || zNoisy > kMaxRangeM) continue;
      // Z16 at depth_scale: round to the nearest unit (1 mm), saturating at 65535.
      const double units = std::floor(zNoisy / calib_.depthScaleM + 0.5);
      out[u] = static_cast<std::uint16_t>(std::min(units, 65535.0));
    }
  }
  // Isolated dropouts, then small invalid blobs (no texture, specular spots).
  for (int v = 0; v < kDepthHeight; ++v) {
    std::uint16_t* out = depth.row(v);
    for (int u = 0; u < kDepthWidth; ++u)
      if (depthRng.chance(spec_.dropoutFrac)) out[u] = 0;
  }
  {
    const int blobs = static_cast<int>(spec_.holeFrac * kDepthWidth * kDepthHeight / 50.0);
    for (int i = 0; i < blobs; ++i) {
      const int cu = depthRng.uniformInt(0, kDepthWidth - 1), cv = depthRng.uniformInt(0, kDepthHeight - 1);
      const int rad = depthRng.uniformInt(2, 5);
      for (int dv = -rad; dv <= rad; ++dv)
        for (int du = -rad; du <= rad; ++du)
          if (du * du + dv * dv <= rad * rad && depth.contains(cu + du, cv + dv)) depth.at(cu + du, cv + dv) = 0;
    }
  }

  // Step 7: colour. 2x2 rays a pixel (soft edges), each shaded by material, sun (Lambert)
  // and optional cast shadows; then exposure, a linear brightness gradient, white balance
  // and sensor noise, rounded to 8 bits.
  // Rays that miss the ground (steep oblique views) see a pale, unsaturated sky that no
  // HSV box accepts.
  const Vector3d sky(0.72, 0.80, 0.88);
  for (int v = 0; v < kColorHeight; ++v) {
    Rgb8* out = color.row(v);
    for (int u = 0; u < kColorWidth; ++u) {
      Vector3d acc(0, 0, 0);
      for (int s = 0; s < 4; ++s) {
        const std::size_t rayAt = (static_cast<std::size_t>(2 * v + (s >> 1)) * (2 * kColorWidth) +
                                 static_cast<std::size_t>(2 * u + (s & 1))) * 2;
        const double xn = colorRays_[rayAt], yn = colorRays_[rayAt + 1];
        const Ray ray{scene.colorCam.origin, scene.colorCam.camToWorld * Vector3d(xn, yn, 1)};
        const Hit hit = traceRay(scene, ray, 1, xn, yn, 1e-9, 1e9, true, -1);
        if (hit.box == -2) {
          acc += sky;
          continue;
        }
        const Vector3d p = ray.origin + hit.t * ray.dir;
        Vector3d albedo, normal(0, 0, 1);
        if (hit.box == -1) {
          albedo = groundAlbedo(scene.ground, p.x(), p.y(), scene.textureSalt);
          // Later patches lie on earlier ones.
          for (int i = 0; i < scene.patchCount; ++i) {
            const Patch& patch = scene.patches[i];
            const Vector3d l = patch.rect.toLocal(p);
            if (std::fabs(l.x()) <= patch.rect.half.x() && std::fabs(l.y()) <= patch.rect.half.y())
              albedo = patch.grass ? groundAlbedo(Ground::Grass, p.x(), p.y(), scene.textureSalt) : patch.albedo;
          }
        } else {
          const SceneBox& b = scene.boxes[hit.box];
          albedo = b.albedo;
          normal = faceNormal(b.box, hit.face);
          if (b.magnet && hit.face == BoxFace::Top) {
            const Vector3d l = b.box.toLocal(p);
            // The plate: a darker, slightly greyer shade of the brick colour, or white.
            if (b.whitePlate) {
              if (std::fabs(l.x()) <= kMagnetHalfLengthM) albedo = Vector3d(0.8, 0.8, 0.78);
            } else if (std::fabs(l.x()) <= kMagnetHalfLengthM && std::fabs(l.y()) <= kMagnetHalfWidthM) {
              albedo = (0.9 * albedo + 0.1 * Vector3d(0.5, 0.5, 0.5)) * 0.85;
            }
          }
          // Foam texture: a few percent of brightness at 3 cm.
          albedo *= 0.97 + 0.06 * valueNoise(p.x() + p.z(), p.y() - p.z(), 0.03, scene.textureSalt + 7);
        }
        // Lambert with an ambient floor, normalised so a lit top face keeps its albedo: the
        // brick colours then stay inside the HSV boxes unless shadow or gradient push them.
        double lambert = std::max(0.0, normal.dot(light.sun));
        if (light.shadows && lambert > 0) {
          const Ray toSun{p + normal * 1e-6, light.sun};
          if (traceRay(scene, toSun, -1, 0, 0, 1e-9, 1e9, false, -1).box != -2) lambert = 0;
        }
        acc += albedo * ((light.ambient + (1 - light.ambient) * lambert) / light.topLight);
      }
      // Box filter of the 2x2 subsamples: edges blend over about one pixel, like a lens.
      acc *= 0.25;
      const double gx = (u + 0.5) / kColorWidth * 2 - 1, gy = (v + 0.5) / kColorHeight * 2 - 1;
      const double gain = light.exposure * (1 + light.gradient * (light.gradX * gx + light.gradY * gy) * 0.7071);
      double rgb[3];
      for (int c = 0; c < 3; ++c) {
        const double value = acc[c] * gain * light.gain[c] * 255.0 + colorRng.normal() * spec_.colorNoiseDn;
        // Round half up then clamp: saturation is realistic for bright sand in sun.
        rgb[c] = std::clamp(std::floor(value + 0.5), 0.0, 255.0);
      }
      out[u] = Rgb8{static_cast<std::uint8_t>(rgb[0]), static_cast<std::uint8_t>(rgb[1]), static_cast<std::uint8_t>(rgb[2])};
    }
  }

  // Step 8: truth. Every brick's top-face centre in the depth frame. Visible = a 9 x 5 grid
  // on the top face (corners and edges included) projects inside both images, within the depth
  // range, and each sample's ray from both cameras reaches it before any other box.
  truth.frame = frameIndex;
  truth.bricks.clear();
  if (info != nullptr) {
    *info = SceneInfo{};
    info->ground = scene.ground;
    info->altitudeM = scene.altitudeM;
    info->tiltRad = scene.tiltRad;
    // World up (0, 0, 1) and the ground z = 0 in the depth frame: n = R^T up, d = -n.c.
    const Vector3d up = scene.depthCam.camToWorld.transpose() * Vector3d::UnitZ();
    info->groundNormal = Eigen::Vector3d(up.x(), up.y(), up.z());
    info->groundD = -up.dot(scene.depthCam.toCamera(Vector3d::Zero()));
    info->wrongBoxes = wrongPlaced;
    info->plates = platesPlaced;
    info->grassPatches = grassPlaced;
  }
  for (int i = 0; i < scene.boxCount; ++i) {
    const SceneBox& b = scene.boxes[i];
    if (b.kind != BoxKind::Brick) continue;
    // Truth covers every real brick, visible or not (RECORDING.md: invisible bricks are
    // neither required nor counted as false positives); distractors are not bricks.
    const Vector3d top = b.box.toWorld(Vector3d(0, 0, b.box.half.z()));
    const Vector3d centre = scene.depthCam.toCamera(top);
    bool visible = true;
    for (int gy = 0; gy < 5 && visible; ++gy) {
      for (int gx = 0; gx < 9 && visible; ++gx) {
        const Vector3d local{b.box.half.x() * (gx / 4.0 - 1), b.box.half.y() * (gy / 2.0 - 1),
                             b.box.half.z()};
        const Vector3d sample = b.box.toWorld(local);
        const Pose* poses[2] = {&scene.depthCam, &scene.colorCam};
        const Intrinsics* intr[2] = {&din, &cin};
        for (int cam = 0; cam < 2 && visible; ++cam) {
          const Vector3d pc = poses[cam]->toCamera(sample);
          double pu, pv;
          if (!projectToPixel(*intr[cam], pc, &pu, &pv) || !insideImage(*intr[cam], pu, pv, 0.0)) {
            visible = false;
            break;
          }
          // Depth must be able to see it at all: beyond the range limits it reads 0.
          if (cam == 0 && (pc.z() < kMinRangeM || pc.z() > kMaxRangeM)) visible = false;
          // The camera is above every top face, so only another box can hide the sample.
          const Ray ray{poses[cam]->origin, sample - poses[cam]->origin};
          if (traceRay(scene, ray, -1, 0, 0, 1e-9, 1 - 1e-7, false, i).box != -2) visible = false;
        }
      }
    }
    io::TruthBrick tb;
    tb.color = config_.classes[static_cast<std::size_t>(b.classId)].name;
    tb.center[0] = centre.x(), tb.center[1] = centre.y(), tb.center[2] = centre.z();
    tb.visible = visible;
    truth.bricks.push_back(tb);
    if (info != nullptr) {
      BrickInfo bi;
      bi.classId = b.classId;
      bi.level = b.level;
      bi.topHeightM = top.z();
      bi.magnet = b.magnet;
      bi.whitePlate = b.whitePlate;
      bi.lengthM = 2 * b.box.half.x(), bi.widthM = 2 * b.box.half.y(), bi.heightM = 2 * b.box.half.z();
      for (int corner = 0; corner < 4; ++corner) {
        const Vector3d local{(corner & 1) ? b.box.half.x() : -b.box.half.x(), (corner & 2) ? b.box.half.y() : -b.box.half.y(),
                             b.box.half.z()};
        const Vector3d pc = scene.depthCam.toCamera(b.box.toWorld(local));
        for (int k = 0; k < 3; ++k) bi.topCorners[corner][k] = pc[k];
      }
      info->bricks.push_back(bi);
    }
  }
  return Status::ok();
}

}  // namespace cuboid::synth
