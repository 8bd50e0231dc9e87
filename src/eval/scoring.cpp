// SPDX-License-Identifier: MIT
// Matching detections to truth bricks (RECORDING.md "Scoring"), and the tallies of a run.
#include "eval/scoring.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace cuboid::eval {
namespace {

// Matching radius and the "correct" radius of RECORDING.md.
constexpr double kMatchM = 0.10;
constexpr double kCorrectM = 0.05;

double distance(const double a[3], const double b[3]) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

const char* distanceBinName(int bin) {
  static const char* const kNames[kDistanceBins] = {"0-2 m", "2-4 m", "4-6 m", "6-8 m", ">8 m"};
  return bin >= 0 && bin < kDistanceBins ? kNames[bin] : "?";
}

int distanceBin(const double c[3]) {
  const double r = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  const int bin = static_cast<int>(r / 2.0);
  return std::clamp(bin, 0, kDistanceBins - 1);
}

double Tally::precision() const {
  const std::size_t tp = correct + drifted;
  return tp + falsePositives == 0 ? 1.0 : static_cast<double>(tp) / static_cast<double>(tp + falsePositives);
}

double Tally::recall() const {
  return visible == 0 ? 1.0 : static_cast<double>(correct + drifted) / static_cast<double>(visible);
}

double Tally::meanErrorM() const {
  if (errorsM.empty()) return 0;
  double sum = 0;
  for (double e : errorsM) sum += e;
  return sum / static_cast<double>(errorsM.size());
}

double Tally::p95ErrorM() const { return percentile(errorsM, 95); }

void Tally::merge(const Tally& o) {
  visible += o.visible;
  correct += o.correct;
  drifted += o.drifted;
  falsePositives += o.falsePositives;
  ignored += o.ignored;
  errorsM.insert(errorsM.end(), o.errorsM.begin(), o.errorsM.end());
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  // Nearest rank: the smallest value with at least p% of the sample at or below it.
  const double rank = std::ceil(p / 100.0 * static_cast<double>(values.size()));
  const std::size_t index = rank < 1 ? 0 : static_cast<std::size_t>(rank) - 1;
  return values[std::min(index, values.size() - 1)];
}

Tally& Score::classTally(const std::string& name) {
  for (auto& entry : perClass) {
    if (entry.first == name) return entry.second;
  }
  perClass.emplace_back(name, Tally{});
  return perClass.back().second;
}

void Score::addFrame(const io::ParsedFrame& detected, const io::TruthFrame* truth) {
  ++frames;
  frameMs.push_back(detected.ms);
  if (truth == nullptr) ++framesWithoutTruth;
  // Bricks outside the scored range count as not visible (see minRangeM).
  std::vector<io::TruthBrick> bricks = truth ? truth->bricks : std::vector<io::TruthBrick>{};
  for (io::TruthBrick& b : bricks) {
    const double r = std::sqrt(b.center[0] * b.center[0] + b.center[1] * b.center[1] + b.center[2] * b.center[2]);
    if (r < minRangeM || r > maxRangeM) b.visible = false;
  }

  // Step 1: visible bricks are what recall counts.
  for (const io::TruthBrick& b : bricks) {
    if (!b.visible) continue;
    ++all.visible;
    ++classTally(b.color).visible;
    ++perDistance[distanceBin(b.center)].visible;
  }

  // Step 2: every (detection, visible brick of its colour) pair within the match radius,
  // nearest first; each side is used at most once.
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t d = 0; d < detected.detections.size(); ++d) {
    for (std::size_t b = 0; b < bricks.size(); ++b) {
      if (!bricks[b].visible || bricks[b].color != detected.detections[d].color) continue;
      const double dist = distance(detected.detections[d].center, bricks[b].center);
      if (dist <= kMatchM) pairs.emplace_back(dist, d, b);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> detUsed(detected.detections.size(), false), brickUsed(bricks.size(), false);
  for (const auto& [dist, d, b] : pairs) {
    if (detUsed[d] || brickUsed[b]) continue;
    detUsed[d] = brickUsed[b] = true;
    const bool ok = dist <= kCorrectM;
    for (Tally* t : {&all, &classTally(bricks[b].color), &perDistance[distanceBin(bricks[b].center)]}) {
      (ok ? t->correct : t->drifted) += 1;
      t->errorsM.push_back(dist);
    }
  }

  // Step 3: unmatched detections. Near an invisible brick of the same colour: neither
  // required nor false (RECORDING.md). Otherwise false; near an unmatched visible brick of
  // another colour it is also a colour confusion.
  for (std::size_t d = 0; d < detected.detections.size(); ++d) {
    if (detUsed[d]) continue;
    const io::ParsedDetection& det = detected.detections[d];
    bool nearInvisible = false;
    const io::TruthBrick* confused = nullptr;
    for (std::size_t b = 0; b < bricks.size(); ++b) {
      const double dist = distance(det.center, bricks[b].center);
      if (dist > kMatchM) continue;
      if (!bricks[b].visible && bricks[b].color == det.color) nearInvisible = true;
      if (bricks[b].visible && bricks[b].color != det.color && !brickUsed[b]) confused = &bricks[b];
    }
    Tally* tallies[] = {&all, &classTally(det.color), &perDistance[distanceBin(det.center)]};
    for (Tally* t : tallies) (nearInvisible ? t->ignored : t->falsePositives) += 1;
    if (!nearInvisible && confused != nullptr) {
      auto it = std::find_if(confusions.begin(), confusions.end(), [&](const Confusion& c) {
        return c.truth == confused->color && c.detected == det.color;
      });
      if (it == confusions.end()) {
        confusions.push_back({confused->color, det.color, 1});
      } else {
        ++it->count;
      }
    }
  }
}

}  // namespace cuboid::eval
