// SPDX-License-Identifier: MIT
// cuboid eval: run the detector on recordings and score it against their truth.jsonl.
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/common.h"
#include "drivers/replay_source.h"
#include "eval/scoring.h"
#include "io/detection_jsonl.h"
#include "io/truth_jsonl.h"
#include "platform/sys.h"

namespace cuboid::app {
namespace {

constexpr const char* kUsage =
    "usage: cuboid eval RECORDING... [--config FILE] [--frames A:B] [--json]\n"
    "                   [--range MIN:MAX] [--require-precision P] [--require-recall R]\n"
    "\n"
    "Runs the detector over each recording and scores its output against the recording's\n"
    "truth.jsonl by the rules of ../shared/RECORDING.md (\"Scoring\"): precision, recall,\n"
    "correct (<= 5 cm) and drifted (<= 10 cm) matches, centre error mean and p95, per class,\n"
    "by distance (0-2, 2-4, 4-6, 6-8 m), colour confusions, and time per frame.\n"
    "Recordings without truth.jsonl are scored as negatives: every detection is false.\n"
    "\n"
    "  --json                  one JSON object on standard output instead of the table\n"
    "  --range MIN:MAX         only bricks MIN..MAX metres from the camera are required;\n"
    "                          others count like invisible ones (default: all)\n"
    "  --require-precision P   exit 3 when overall precision is below P (0..1)\n"
    "  --require-recall R      exit 3 when overall recall is below R (0..1)\n"
    "\n"
    "exit: 0 ok, 1 bad input, 2 usage, 3 a --require-* target was missed\n";

constexpr int kExitTargetMissed = 3;

void printTallyRow(const char* name, const eval::Tally& t) {
  std::printf("  %-10s %7zu %8zu %8zu %6zu %9.1f%% %8.1f%% %8.1f %8.1f\n", name, t.visible, t.correct, t.drifted,
              t.falsePositives, 100.0 * t.precision(), 100.0 * t.recall(), 100.0 * t.meanErrorM(),
              100.0 * t.p95ErrorM());
}

void printTallyJson(std::FILE* out, const eval::Tally& t) {
  std::fprintf(out,
               "{\"visible\": %zu, \"correct\": %zu, \"drifted\": %zu, \"false_positives\": %zu, \"ignored\": %zu, "
               "\"precision\": %.6f, \"recall\": %.6f, \"center_error_mean_m\": %.5f, \"center_error_p95_m\": %.5f}",
               t.visible, t.correct, t.drifted, t.falsePositives, t.ignored, t.precision(), t.recall(), t.meanErrorM(),
               t.p95ErrorM());
}

// Runs one recording into `score`. Returns false (after printing why) when it cannot run.
bool scoreRecording(const std::string& dir, const Config& config, const FrameRange& range, eval::Score& score,
                    std::size_t& skipped) {
  RunSetup setup;
  setup.command = "eval";
  setup.range = range;
  setup.detectorErrorNamesRecording = true;  // several recordings: say which one
  RecordingRun run;
  if (!openRecordingAndDetector(setup, dir, config, run)) return false;
  ReplaySource& source = *run.source;
  Detector& detector = *run.detector;
  Sys& sys = posixSys();

  // Truth: by frame number. A missing truth.jsonl means a negative set.
  std::map<std::uint32_t, io::TruthFrame> truth;
  const std::string truthPath = dir + "/truth.jsonl";
  const std::int64_t size = sys.fileSize(truthPath.c_str());
  const bool haveTruth = size >= 0;
  if (haveTruth) {
    std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
    const std::int64_t got = readWholeFile(sys, truthPath.c_str(), bytes.data(), bytes.size());
    Result<std::vector<io::TruthFrame>> parsed =
        io::parseTruthJsonl(ByteSpan(bytes.data(), got < 0 ? 0 : static_cast<std::size_t>(got)));
    if (got < 0 || !parsed.isOk()) {
      std::fprintf(stderr, "cuboid eval: %s: %s\n", truthPath.c_str(), got < 0 ? "cannot read" : parsed.status().message());
      return false;
    }
    for (io::TruthFrame& f : parsed.value()) truth[f.frame] = std::move(f);
  }

  // Score exactly what `cuboid detect` prints: format each result, then parse it back.
  static char line[io::kMaxDetectionLine];
  static const io::TruthFrame kEmpty;
  Frame frame;
  for (;;) {
    const NextFrame got = nextFrame("eval", source, frame);
    if (got == NextFrame::Failed) return false;
    if (got == NextFrame::End) break;
    if (got == NextFrame::Skipped) {
      ++skipped;
      continue;
    }
    const FrameResult r = detector.process(frame);
    const std::size_t n = io::formatDetectionLine(r, detector.classNames(),
                                                  MutableByteSpan(reinterpret_cast<unsigned char*>(line), sizeof line));
    Result<io::ParsedFrame> parsed = io::parseDetectionLine(ByteSpan(reinterpret_cast<unsigned char*>(line), n));
    if (!parsed.isOk()) {
      std::fprintf(stderr, "cuboid eval: internal: own output does not parse: %s\n", parsed.status().message());
      return false;
    }
    const auto it = truth.find(frame.number);
    score.addFrame(parsed.value(), it != truth.end() ? &it->second : (haveTruth ? nullptr : &kEmpty));
  }
  return true;
}

}  // namespace

int runEval(int argc, char** argv) {
  std::vector<std::string> recordings;
  RunOptions run;  // --config, --frames
  Status error;
  bool json = false;
  double needPrecision = -1, needRecall = -1;
  double minRange = 0, maxRange = 1e9;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const bool hasValue = i + 1 < argc;
    if (std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0) {
      std::fputs(kUsage, stdout);
      return kExitOk;
    } else if (std::strcmp(a, "--json") == 0) {
      json = true;
    } else if (std::strcmp(a, "--range") == 0 && hasValue) {
      const char* v = argv[++i];
      if (!parseDistanceRange(v, &minRange, &maxRange)) {
        std::fprintf(stderr, "cuboid eval: --range \"%s\": expected MIN:MAX metres, MIN < MAX\n", v);
        return kExitUsage;
      }
    } else if (const RunOption shared = parseRunOption(argc, argv, i, run, &error);
               shared == RunOption::Taken || shared == RunOption::BadValue) {
      if (shared == RunOption::BadValue) {
        std::fprintf(stderr, "cuboid eval: %s\n\n%s", error.message(), kUsage);
        return kExitUsage;
      }
    } else if ((std::strcmp(a, "--require-precision") == 0 || std::strcmp(a, "--require-recall") == 0) && hasValue) {
      char* end = nullptr;
      const double v = std::strtod(argv[++i], &end);
      if (end == argv[i] || *end != '\0' || !(v >= 0 && v <= 1)) {
        std::fprintf(stderr, "cuboid eval: %s \"%s\": expected a number in 0..1\n", a, argv[i]);
        return kExitUsage;
      }
      (a[10] == 'p' ? needPrecision : needRecall) = v;
    } else if (a[0] == '-') {
      std::fprintf(stderr, "cuboid eval: unknown option or missing value: \"%s\"\n\n%s", a, kUsage);
      return kExitUsage;
    } else {
      recordings.emplace_back(a);
    }
  }
  if (recordings.empty()) {
    std::fprintf(stderr, "cuboid eval: no recording given\n\n%s", kUsage);
    return kExitUsage;
  }
  Config config;
  if (!loadConfigOrReport("eval", run.configPath, &config)) return kExitBadInput;

  eval::Score score;
  score.minRangeM = minRange;
  score.maxRangeM = maxRange;
  std::size_t skipped = 0;
  for (const std::string& r : recordings) {
    if (!scoreRecording(r, config, run.range, score, skipped)) return kExitBadInput;
  }

  const double medianMs = eval::percentile(score.frameMs, 50), p99Ms = eval::percentile(score.frameMs, 99);
  if (json) {
    std::printf("{\"recordings\": %zu, \"frames\": %zu, \"skipped\": %zu, \"all\": ", recordings.size(), score.frames,
                skipped);
    printTallyJson(stdout, score.all);
    std::printf(", \"classes\": {");
    for (std::size_t i = 0; i < score.perClass.size(); ++i) {
      std::printf("%s\"%s\": ", i ? ", " : "", score.perClass[i].first.c_str());
      printTallyJson(stdout, score.perClass[i].second);
    }
    std::printf("}, \"distance\": {");
    for (int b = 0; b < eval::kDistanceBins; ++b) {
      std::printf("%s\"%s\": ", b ? ", " : "", eval::distanceBinName(b));
      printTallyJson(stdout, score.perDistance[static_cast<std::size_t>(b)]);
    }
    std::printf("}, \"confusions\": [");
    for (std::size_t i = 0; i < score.confusions.size(); ++i) {
      std::printf("%s{\"truth\": \"%s\", \"detected\": \"%s\", \"count\": %zu}", i ? ", " : "",
                  score.confusions[i].truth.c_str(), score.confusions[i].detected.c_str(), score.confusions[i].count);
    }
    std::printf("], \"median_ms\": %.4f, \"p99_ms\": %.4f}\n", medianMs, p99Ms);
  } else {
    std::printf("cuboid eval: %zu recording(s), %zu frames (%zu skipped)\n\n", recordings.size(), score.frames, skipped);
    std::printf("  %-10s %7s %8s %8s %6s %10s %9s %8s %8s\n", "", "visible", "correct", "drifted", "false", "precision",
                "recall", "err cm", "p95 cm");
    printTallyRow("all", score.all);
    for (const auto& [name, t] : score.perClass) printTallyRow(name.c_str(), t);
    std::printf("\n  by distance\n");
    for (int b = 0; b < eval::kDistanceBins; ++b)
      printTallyRow(eval::distanceBinName(b), score.perDistance[static_cast<std::size_t>(b)]);
    std::printf("\n  colour confusions: %s\n", score.confusions.empty() ? "none" : "");
    for (const eval::Confusion& c : score.confusions)
      std::printf("    %s detected as %s: %zu\n", c.truth.c_str(), c.detected.c_str(), c.count);
    std::printf("\n  time per frame: median %.3f ms, p99 %.3f ms\n", medianMs, p99Ms);
  }
  if ((needPrecision >= 0 && score.all.precision() < needPrecision) ||
      (needRecall >= 0 && score.all.recall() < needRecall)) {
    std::fprintf(stderr, "cuboid eval: target missed: precision %.4f (need %.4f), recall %.4f (need %.4f)\n",
                 score.all.precision(), needPrecision, score.all.recall(), needRecall);
    return kExitTargetMissed;
  }
  return kExitOk;
}

}  // namespace cuboid::app
