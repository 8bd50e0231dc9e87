// SPDX-License-Identifier: MIT
// Scoring detections against ground truth by the rules of ../shared/RECORDING.md "Scoring".
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "io/detection_jsonl.h"
#include "io/truth_jsonl.h"

namespace cuboid::eval {

/// Distance bins of the report: [0,2) [2,4) [4,6) [6,8) and >= 8 m, by the brick's (or, for
/// an unmatched detection, the detection's) distance from the depth camera.
constexpr int kDistanceBins = 5;
const char* distanceBinName(int bin);
int distanceBin(const double center[3]);

/// Counts for one slice (all, a class, a distance bin).
struct Tally {
  std::size_t visible = 0;         ///< visible truth bricks
  std::size_t correct = 0;         ///< matched within 0.05 m
  std::size_t drifted = 0;         ///< matched within 0.10 m but beyond 0.05 m
  std::size_t falsePositives = 0;  ///< unmatched, not near an invisible brick of its colour
  std::size_t ignored = 0;         ///< unmatched but near an invisible brick of its colour
  std::vector<double> errorsM;     ///< centre error of every match

  double precision() const;  ///< (correct+drifted)/(correct+drifted+falsePositives); 1 when none
  double recall() const;     ///< (correct+drifted)/visible; 1 when no visible brick
  double meanErrorM() const;
  double p95ErrorM() const;
  void merge(const Tally& other);
};

/// One colour confusion: a detection of `detected` lying within 0.10 m of a visible brick
/// of another colour, `truth`, that no detection of its own colour matched.
struct Confusion {
  std::string truth, detected;
  std::size_t count = 0;
};

struct Score {
  Tally all;
  std::vector<std::pair<std::string, Tally>> perClass;  ///< in first-seen order
  std::array<Tally, kDistanceBins> perDistance;
  std::vector<Confusion> confusions;
  std::size_t frames = 0;
  std::size_t framesWithoutTruth = 0;  ///< detection lines whose frame has no truth line
  std::vector<double> frameMs;         ///< `ms` of every scored frame
  /// Only bricks at this range (metres from the depth camera) are required; the others are
  /// treated like invisible ones (neither required nor false when found). Default: all.
  double minRangeM = 0, maxRangeM = 1e9;

  /// Adds one frame. `truth` may be null (no truth line for that frame): every detection
  /// then counts as a false positive, and framesWithoutTruth goes up.
  void addFrame(const io::ParsedFrame& detected, const io::TruthFrame* truth);
  Tally& classTally(const std::string& name);
};

/// Median and 99th percentile of a sample (nearest-rank); 0 for an empty one.
double percentile(std::vector<double> values, double p);

}  // namespace cuboid::eval
