// SPDX-License-Identifier: MIT
// Connected components of a class map: 8-connected, run-based union-find, per-region stats.
#pragma once

#include <cstdint>
#include <memory>

#include "color/row_span.h"
#include "cuboid/image_view.h"
#include "cuboid/span.h"
#include "cuboid/status.h"

namespace cuboid {

/// Statistics of one connected region. Coordinates are colour pixels, (x, y) = (column,
/// row), a pixel's centre at integer coordinates.
struct ComponentStats {
  int id = -1;        ///< index in ComponentLabeler::components() (ids in raster order of startX/startY)
  int classId = -1;   ///< 0-based class (class map label - 1)
  int areaPx = 0;     ///< pixel count
  int bbox[4] = {0, 0, 0, 0};  ///< x0 y0 x1 y1, inclusive
  int startX = 0, startY = 0;  ///< first pixel in raster order (top row, left-most): contour start
  int runs = 0;                ///< horizontal runs (a solid region has about one a row; texture many)
  std::int64_t sumX = 0, sumY = 0;                ///< sum of x, of y (exact)
  std::int64_t sumXX = 0, sumYY = 0, sumXY = 0;   ///< raw second moments (exact)

  float centroidX() const { return static_cast<float>(static_cast<double>(sumX) / areaPx); }
  float centroidY() const { return static_cast<float>(static_cast<double>(sumY) / areaPx); }
  /// Central second moments divided by the area (px^2): mu20 = var(x), mu02 = var(y), mu11.
  void centralMoments(double& mu20, double& mu02, double& mu11) const;
  /// Angle of the major axis from the moments, radians in (-pi/2, pi/2], image frame
  /// (x right, y down: a positive angle turns from +x towards +y). 0 for a round region.
  float orientationRad() const;
};

/// Labels the connected regions of a class map (0 = no class, k = class k-1), 8-connected,
/// two different classes never joining. Two passes over horizontal runs: pass 1 finds the runs
/// eight or sixteen labels at a time (only where a label changes) and links each run to the
/// touching runs of the row above with a union-find whose nodes interleave parent and size
/// (the size is the region's pixel count); pass 2 numbers the roots and sums the statistics
/// run by run. The component map is painted from the runs only when asked for
/// (componentMap()). No recursion, no heap after configure().
///
/// Memory: configure() sizes the run table for the worst case (every pixel its own run,
/// width * height runs, 17 bytes each), so runs can never overflow; the only capacity of the
/// frame loop is maxComponents, the number of regions that get an id and statistics.
class ComponentLabeler {
public:
  /// What one label() call found.
  struct Counts {
    int found = 0;    ///< connected regions (all sizes, all classes)
    int small = 0;    ///< regions below minAreaPx: no id, -1 in the map
    int dropped = 0;  ///< regions at or above minAreaPx that did not fit maxComponents
    bool truncated = false;  ///< rows left unread: their runs broke configure()'s minRunLength
  };

  /// Sizes all memory. Errors: InvalidArgument for a non-positive size or maxComponents,
  /// OutOfRange for a side over 32767 or more than 2^27 pixels. With minRunLength L > 1 the
  /// caller promises maps whose runs are all at least L pixels long (an opened mask: L = 3),
  /// and the run table holds ceil(width / L) runs a row instead of width; a map that breaks
  /// the promise is not overrun: the rows from the first that would not fit count as empty
  /// (Counts::truncated).
  Status configure(int width, int height, int maxComponents, int minRunLength = 1);

  /// Labels `classMap` (configured size, else nothing happens and Counts are zero). Regions
  /// of fewer than minAreaPx pixels and regions beyond maxComponents (in raster order) get
  /// no id. Deterministic: ids follow the raster order of each region's first pixel.
  /// Only rows rowFirst..rowLast (clipped to the image; rowLast < 0: to the last row) are
  /// read: the others count as empty (no runs), which saves their scan when the caller knows
  /// they hold no label. Likewise with `spans` (height entries, e.g. from
  /// ClassTable::labelImage) only columns spans[y] of row y are read (clipped to the image).
  Counts label(const ImageView<const std::uint8_t>& classMap, int minAreaPx, int rowFirst = 0, int rowLast = -1,
               const RowSpan* spans = nullptr);

  /// Regions with an id, by id. Valid until the next label().
  Span<const ComponentStats> components() const { return Span<const ComponentStats>(stats_.get(), statCount_); }
  /// Per pixel: the region id, or -1 (no class, small or dropped region). The map is painted
  /// from the runs on the first call after label() (O(pixels of kept regions), no heap), so
  /// a frame loop that never asks for it never pays the 4-byte-a-pixel writes. Not
  /// thread-safe against a concurrent label() or componentMap() on the same labeller.
  ImageView<const std::int32_t> componentMap() const;

  /// One horizontal run of equal non-zero class-map labels.
  struct Run {
    std::uint16_t x0, x1;  ///< inclusive columns
    std::uint8_t cls;      ///< class map label
  };
  /// Row y's runs (0 <= y < height(); all classes, left to right) and, at the same index in
  /// rowRunIds, each run's region id (-1: small or dropped). The pixels of region `id` in
  /// row y are exactly the runs whose id is `id`. Valid until the next label().
  Span<const Run> rowRuns(int y) const {
    return Span<const Run>(runs_.get() + rowStart_[y], static_cast<std::size_t>(rowStart_[y + 1] - rowStart_[y]));
  }
  Span<const std::int32_t> rowRunIds(int y) const {
    return Span<const std::int32_t>(runComp_.get() + rowStart_[y],
                                    static_cast<std::size_t>(rowStart_[y + 1] - rowStart_[y]));
  }
  int width() const { return width_; }
  int height() const { return height_; }

private:
  struct UfNode {
    std::int32_t parent;  ///< parent run; a root is its own parent and has the smallest index of its set
    std::int32_t size;    ///< pixels of the set (meaningful at the root)
  };
  /// Appends the runs of columns [x0, x1) of one class-map row at index n (uf_ singletons),
  /// the columns outside counting as 0; returns the new count.
  std::int32_t extractRuns(const std::uint8_t* row, std::int32_t n, int x0, int x1);
  std::int32_t find(std::int32_t i);
  void unite(std::int32_t a, std::int32_t b);

  int width_ = 0, height_ = 0, maxComponents_ = 0;
  std::int32_t runCap_ = 0;  ///< runs the table holds for a frame (one row of slack beyond)
  std::unique_ptr<Run[]> runs_;
  std::unique_ptr<UfNode[]> uf_;
  std::unique_ptr<std::int32_t[]> runComp_;   ///< component id of each run, -1 none
  std::unique_ptr<std::int32_t[]> rowStart_;  ///< first run of each row, height + 1 entries
  /// Sums of the column numbers below x and of their squares, x = 0..width: a run's sums are
  /// two differences of these.
  struct ColumnSums {
    std::int64_t x, xx;
  };
  std::unique_ptr<ColumnSums[]> columnSums_;
  // The lazily painted map (componentMap() is logically const: it only caches).
  mutable std::unique_ptr<std::int32_t[]> paintLo_, paintHi_;  ///< per row: columns painted in map_
  mutable bool mapPainted_ = true;  ///< map_ shows the last label() (true: nothing labelled yet)
  std::unique_ptr<ComponentStats[]> stats_;
  int statCount_ = 0;
  mutable Image<std::int32_t> map_;
};

}  // namespace cuboid
