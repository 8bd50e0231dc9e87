// SPDX-License-Identifier: MIT
// A box of known size on a known plane, posed to match a class mask in the colour image.
#pragma once

#include <cstdint>

#include "core/fixed_vector.h"
#include "cuboid/image_view.h"
#include "geometry/brick_fit.h"
#include "geometry/depth_points.h"

namespace cuboid {

/// A box standing on a plane: the plane n.x + d = 0 (depth frame, n towards the camera),
/// its basis (e1, e2) with e1 x e2 = n, the box's bottom and top heights over the plane and
/// its footprint. A pose is the footprint's centre (a, b) in that basis and the angle of its
/// length axis from e1 towards e2.
struct BoxOnPlane {
  float n[3] = {0, 0, -1};
  float d = 0;
  float e1[3] = {1, 0, 0}, e2[3] = {0, 1, 0};
  float bottomM = 0, topM = 0;
  float lengthM = 0, widthM = 0;
};
struct BoxPose {
  float a = 0, b = 0, yawRad = 0;
};

/// What fit() found: the pose, and how its silhouette agrees with the mask.
struct SilhouetteScore {
  int inside = 0;   ///< silhouette pixels in the image (pixel centres inside the projected box)
  int matched = 0;  ///< of those, pixels of the class
  int hidden = 0;   ///< pixels of another class (maybe in front of the box)
  int band = 0;         ///< pixels of the band around the silhouette (in the image)
  int bandMatched = 0;  ///< of those, pixels of the class
  /// The class's share of the silhouette's pixels that are not hidden.
  float agreement() const {
    return inside > hidden ? static_cast<float>(matched) / static_cast<float>(inside - hidden) : 0.0f;
  }
};

/// Two boxes side by side, each posed on its own: the band of each silhouette, and its pixels
/// of the class that the other silhouette does not cover (a third brick, or a larger box).
struct PairBand {
  int band = 0;
  int unexplained = 0;
};

/// A box's silhouette in the colour image and that silhouette grown by a band of bandPx,
/// made once per box for bandUnexplained() (n < 3 or grownN < 3: none).
struct GrownSilhouette {
  Point2f hull[9];
  std::size_t n = 0;
  Point2f grown[37];
  std::size_t grownN = 0;
  int bandPx = 0;
};

/// The pixels of a box's top face in the colour image (pixel centres inside its projected
/// rectangle, read on a grid of at most about 48 x 64): how many, and how many are of the
/// class or of another class.
struct TopCover {
  int pixels = 0;
  int matched = 0;
  int other = 0;
};

/// Poses a box so that its image (the convex hull of its eight projected corners) matches
/// the pixels of one class. Far away a top's outline in depth is good to several
/// centimetres (the noise is 6-9 cm a point at 5 m), its colour pixels to about one.
///
/// The score of a pose counts +1 for each pixel of the class inside the silhouette and -1
/// for each pixel of no class, and the other way round in a band around it (the silhouette
/// dilated by a square of `band` pixels, minus itself): inside should be the class, just
/// outside should not. Pixels of another class count 0 in both: another brick in front may
/// hide part of this one, and a brick of another colour may touch it. Pixels farther out do
/// not count, so a touching brick of the same colour or the base under a stacked brick only
/// makes the score flat towards them, and the band on the opposite side places the box.
/// Sums come from row prefix sums of the mask over a window that holds every pose the
/// search may reach.
///
/// The search is a deterministic hill climb from the given pose: steps along the box's
/// length and width and of its yaw (moving its ends by the step), taking the first move
/// that scores strictly better (the last successful one tried first), halving the step
/// when none does, down to 5 mm. The band is twice as wide as the step in the image (2 to
/// 8 pixels), so a box a step or two off still sees the edge it should move to. The scores are
/// integers, so the path is the same on every platform for the same float inputs. About
/// 48 rows of a silhouette are read (every k-th image row for a near box).
/// configure() sizes every buffer for the whole colour image; fit() never allocates.
class SilhouetteFit {
public:
  void configure(int colorWidth, int colorHeight);

  /// Refines `pose` (in place) within maxShiftM of where it started (and its yaw by at
  /// most what moves the box's ends by maxShiftM, 0.35 rad). False (pose unchanged) when
  /// the map is not colour-sized or the box's image is empty or far outside the image.
  bool fit(const DepthRegistration& reg, const ImageView<const std::uint8_t>& map, std::uint8_t label,
           const BoxOnPlane& box, float maxShiftM, BoxPose* pose, SilhouetteScore* score);

  /// The convex hull of the box's eight corners in the colour image at `pose`
  /// (counter-clockwise, up to 8 vertices); its size.
  static std::size_t silhouette(const DepthRegistration& reg, const BoxOnPlane& box, const BoxPose& pose,
                                Point2f hull[9]);

  /// The top face of `box` at `pose` against the mask (see TopCover). Reads only `map`.
  static TopCover topCover(const DepthRegistration& reg, const ImageView<const std::uint8_t>& map, std::uint8_t label,
                           const BoxOnPlane& box, const BoxPose& pose);

  /// The silhouette of `box` at `pose` and its dilation by a square of bandPx.
  static GrownSilhouette grownSilhouette(const DepthRegistration& reg, const BoxOnPlane& box, const BoxPose& pose,
                                         int bandPx);

  /// The ring around silhouettes[self] from innerPx (0: its edge) to innerPx + bandPx outside
  /// it, and its pixels of `label` that none of the other silhouettes[i] (i < count, grown by
  /// their band) covers: the other tops found beside this one. With more than
  /// kMaxExplaining others, nothing is counted. Reads only `map`.
  static constexpr std::size_t kMaxExplaining = 16;
  static PairBand bandUnexplained(const ImageView<const std::uint8_t>& map, std::uint8_t label,
                                  const GrownSilhouette* silhouettes, std::size_t count, std::size_t self,
                                  int innerPx = 0);

  /// The bands (bandPx wide) of the silhouettes of `box` at poses a and b, and their
  /// pixels of `label` that neither silhouette covers. Reads only pixels of `map`.
  static PairBand pairBand(const DepthRegistration& reg, const ImageView<const std::uint8_t>& map, std::uint8_t label,
                           const BoxOnPlane& box, const BoxPose& a, const BoxPose& b, int bandPx);

private:
  // The score of `pose` over the current window (see fit()), with its pixel counts.
  int evaluate(const DepthRegistration& reg, const BoxOnPlane& box, const BoxPose& pose, int band, int* inside);
  // evaluate() for a candidate of the search: a pose (bit for bit) and band already scored
  // in this fit() give the score they had (evaluate() is a function of them alone within a
  // fit), without the work; every pose scored is remembered.
  int scoreOf(const DepthRegistration& reg, const BoxOnPlane& box, const BoxPose& pose, int band);
  void remember(const BoxPose& pose, int band, int score);
  // The counts over the spans of the last evaluate().
  SilhouetteScore countSpans(const ImageView<const std::uint8_t>& map, std::uint8_t label) const;
  // Extends the prefix sums of window row `j` (image row y0_ + j) to cover the prefix
  // indices iLo .. iHi (see prefix_).
  void extendRow(std::size_t j, int iLo, int iHi);

  int width_ = 0, height_ = 0;
  // Row prefix sums of +1 (class) / -1 (none) / 0 (another class) over the window [x0_, x1_]
  // x [y0_, y1_], built lazily: window row j = y - y0_ holds, at prefix_[j * stride_ + i]
  // for builtLo_[j] <= i <= builtHi_[j] (none while builtLo_[j] > builtHi_[j]), the sum over
  // the columns x0_ .. x0_ + i - 1 less a constant of the row. evaluate() reads differences
  // of one row only, so they are the sums over its columns whatever the constant is, and a
  // row is only built where it is read.
  FixedVector<std::int32_t> prefix_;
  FixedVector<int> builtLo_, builtHi_;
  std::size_t stride_ = 0;
  ImageView<const std::uint8_t> map_;
  std::int32_t term_[256] = {};
  // The poses scored in the current fit(): their bits, band and score.
  struct Scored {
    std::uint32_t a, b, yaw;
    int band, score;
  };
  FixedVector<Scored> scored_;
  // Walks a chain of hull vertices (descending from the top vertex to the bottom one) down
  // the rows rowFirst + r * rowStep_, r < rows: out[r] = the chain's crossing of row r.
  void walkChain(const Point2f* chain, int size, int rowFirst, int rows, float* out) const;
  // The two walkers' crossings of each row in evaluate().
  FixedVector<float> crossA_, crossB_;
  // The pixel span [first, last] of each silhouette row in evaluate() (first > last: none).
  FixedVector<int> spanFirst_, spanLast_;
  int spanRowFirst_ = 0, spanSkip_ = 0, spanRows_ = 0, bandRows_ = 0;
  // The dilated span of rows -bandRows_ .. spanRows_ + bandRows_ - 1 (index + bandRows_).
  FixedVector<int> grownFirst_, grownLast_;
  int x0_ = 0, y0_ = 0, x1_ = -1, y1_ = -1;
  int rowStep_ = 1;  // evaluate() reads the window's rows whose index is a multiple of this
  unsigned evaluations_ = 0;  // evaluate() calls so far (fit() tells fresh scores from remembered ones)
};

}  // namespace cuboid
