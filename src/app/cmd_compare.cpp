// SPDX-License-Identifier: MIT
// cuboid compare: our detector, its ablations and the OpenCV/PCL reference side by side.
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <algorithm>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/common.h"
#include "detector/ablations.h"
#include "drivers/replay_source.h"
#include "eval/scoring.h"
#include "io/detection_jsonl.h"
#include "io/truth_jsonl.h"
#include "platform/sys.h"

namespace cuboid::app {
namespace {

constexpr const char* kUsage =
    "usage: cuboid compare RECORDING... [--peers PATH | --no-peers] [--config FILE] [--range MIN:MAX]\n"
    "                      [--json] [--wall] [--repeat N]\n"
    "\n"
    "Runs every approach on every recording and prints one table, one row per approach:\n"
    "  ours        the detector (colour candidates verified by depth geometry)\n"
    "  color-only  colour stage only; centre = rectangle-centre ray on the raised ground\n"
    "  depth-only  planes and clusters over the whole frame; colour read afterwards\n"
    "  peer        bench/peers/cuboid_peers, the same method on OpenCV + PCL (child process)\n"
    "Each is scored against the recording's truth.jsonl (RECORDING.md \"Scoring\"); a\n"
    "recording without truth.jsonl is a negative set (every detection is a false positive).\n"
    "\n"
    "  --peers PATH   the reference binary (default: $CUBOID_PEERS, else cuboid_peers in the\n"
    "                 build tree next to this executable, bench/peers/)\n"
    "  --no-peers     skip the reference (the table says it was not run)\n"
    "  --config FILE  configuration for every approach (the peer gets the same file)\n"
    "  --range MIN:MAX only bricks MIN..MAX metres from the camera are required (as in eval);\n"
    "                 the others count as not visible\n"
    "  --json         one JSON object instead of the table (with per-distance tallies)\n"
    "  --wall         time frames by wall clock (the detectors' own \"ms\") instead of the\n"
    "                 default process CPU time, which a loaded machine distorts far less\n"
    "  --repeat N     process each frame N times in a row (1..20, default 1) and take the\n"
    "                 fastest as its time; the first run's output is scored. Time a\n"
    "                 virtual machine's host takes from the process counts as its CPU time;\n"
    "                 the fastest of a few runs leaves such bursts out, for every approach\n"
    "\n"
    "Speed ratio = peer median ms / approach median ms, both measured in this run, each\n"
    "on one core (the peer runs OpenCV single-threaded).\n"
    "Every approach runs in a child process (ours and the ablations in a fork of this one,\n"
    "the peer by exec); mem_MiB is that child's peak resident set (wait4 rusage), which\n"
    "includes the recording's frame buffers and, for the peer, the OpenCV/PCL libraries.\n";

// One row of the table: an approach and everything measured about it over all recordings.
struct Approach {
  std::string name;
  bool ran = false;
  std::string error;  // why it did not run / failed ("" when it ran)
  eval::Score score;
  double memBytes = -1;
};

// Truth of one recording by frame number; empty map when it has none. Read with the
// same parser `cuboid eval` uses, so a bad line is named the same way.
Result<std::map<std::uint32_t, io::TruthFrame>> loadTruth(const std::string& path) {
  std::map<std::uint32_t, io::TruthFrame> out;
  if (path.empty()) return out;
  Sys& sys = posixSys();
  const std::int64_t size = sys.fileSize(path.c_str());
  if (size < 0) return Status::error(Errc::Io, "%s: cannot read: %s", path.c_str(), std::strerror(static_cast<int>(-size)));
  std::string text(static_cast<std::size_t>(size), '\0');
  const std::int64_t got = readWholeFile(sys, path.c_str(), text.data(), text.size());
  if (got < 0) return Status::error(Errc::Io, "%s: cannot read: %s", path.c_str(), std::strerror(static_cast<int>(-got)));
  auto parsed = io::parseTruthJsonl(ByteSpan(reinterpret_cast<const unsigned char*>(text.data()), static_cast<std::size_t>(got)));
  if (!parsed.isOk()) {
    Status s = parsed.status();
    s.withContext("%s", path.c_str());
    return s;
  }
  for (io::TruthFrame& t : parsed.value()) out[t.frame] = std::move(t);
  return out;
}

// Scores one approach's frames of one recording. A frame with no truth line (or a
// recording without truth.jsonl: a negative set) scores every detection as false.
void scoreFrames(const std::vector<io::ParsedFrame>& frames, const std::map<std::uint32_t, io::TruthFrame>& truth,
                 bool hasTruth, eval::Score& score) {
  for (const io::ParsedFrame& f : frames) {
    const auto it = truth.find(f.frame);
    score.addFrame(f, hasTruth && it != truth.end() ? &it->second : nullptr);
  }
}

// Writes all of `bytes` to fd (a pipe to the parent).
bool writeAll(int fd, const unsigned char* bytes, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, bytes, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    bytes += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

// The body of an in-process approach, run in a forked child: the detector over one
// recording, each frame's line through the same formatter the peer uses, into `fd`.
// Returns the child's exit code (messages on stderr name the problem).
// Process CPU time, milliseconds (the child runs one thread, so this is the detector's).
double cpuMs() {
  timespec ts{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

int detectInto(int fd, const char* dir, const Config& config, int which, bool wall, int repeat) {
  RunSetup setup;
  setup.command = "compare";
  setup.range.last = ReplayOptions{}.lastFrame;  // every frame: the replay default range
  setup.factory = which == 0 ? &Detector::create : which == 1 ? &createColorOnlyDetector : &createDepthOnlyDetector;
  RecordingRun run;
  if (!openRecordingAndDetector(setup, dir, config, run)) return kExitBadInput;
  ReplaySource& source = *run.source;
  Detector& detector = *run.detector;
  std::vector<unsigned char> line(io::detectionLineCapacity(static_cast<std::size_t>(config.capacities.maxDetections),
                                                            static_cast<std::size_t>(config.capacities.maxRegions)));
  Frame frame;
  for (;;) {
    const NextFrame got = nextFrame("compare", source, frame);
    if (got == NextFrame::Failed) return kExitBadInput;
    if (got == NextFrame::End) break;
    if (got == NextFrame::Skipped) continue;
    // Deterministic: every repeat gives the first run's output; only the time is kept.
    double best = 0;
    FrameResult r;
    for (int k = 0; k < repeat; ++k) {
      const double c0 = cpuMs();
      r = detector.process(frame);
      const double ms = wall ? r.ms : cpuMs() - c0;
      best = k == 0 ? ms : std::min(best, ms);
    }
    r.ms = best;
    const std::size_t n = io::formatDetectionLine(r, detector.classNames(), MutableByteSpan(line.data(), line.size()));
    if (n == 0) {
      std::fprintf(stderr, "cuboid compare: %s: frame %u: detection line too long\n", dir, r.frame);
      return kExitBadInput;
    }
    if (!writeAll(fd, line.data(), n)) return kExitBadInput;
  }
  return kExitOk;
}

// Every approach runs in its own child process: the in-process ones in a fork of this
// one, the peer by exec. So each is measured the same way: its detection lines come
// through a pipe and are parsed by one parser, and its peak resident set comes from
// wait4's rusage (Linux ru_maxrss, kilobytes; a fork starts with this small process's
// pages). which: 0 ours, 1 colour-only, 2 depth-only, 3 the peer binary.
Status runApproach(int which, const std::string& binary, const char* dir, const Config& config, const char* configPath,
                   bool wall, int repeat, std::vector<io::ParsedFrame>* frames, double* memBytes) {
  int fds[2];
  if (::pipe(fds) != 0) return Status::error(Errc::Io, "pipe: %s", std::strerror(errno));
  std::vector<std::string> args = {binary, dir};
  if (configPath != nullptr) {
    args.push_back("--config");
    args.push_back(configPath);
  }
  if (!wall) args.push_back("--cpu-time");
  if (repeat > 1) {
    args.push_back("--repeat");
    args.push_back(std::to_string(repeat));
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) return Status::error(Errc::Io, "fork: %s", std::strerror(errno));
  if (pid == 0) {
    ::close(fds[0]);
    if (which < 3) ::_exit(detectInto(fds[1], dir, config, which, wall, repeat));
    ::dup2(fds[1], STDOUT_FILENO);
    ::close(fds[1]);
    ::execv(binary.c_str(), argv.data());
    std::fprintf(stderr, "cuboid compare: cannot run %s: %s\n", binary.c_str(), std::strerror(errno));
    ::_exit(127);
  }
  ::close(fds[1]);
  std::string out;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  struct rusage ru {};
  while (::wait4(pid, &status, 0, &ru) < 0 && errno == EINTR) {
  }
  const char* what = which < 3 ? "detector" : binary.c_str();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return Status::error(Errc::Io, "%s on %s: exited with %d", what, dir,
                         WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status));
  *memBytes = std::max(*memBytes, static_cast<double>(ru.ru_maxrss) * 1024.0);
  Result<std::vector<io::ParsedFrame>> parsed =
      io::parseDetectionJsonl(ByteSpan(reinterpret_cast<const unsigned char*>(out.data()), out.size()));
  if (!parsed.isOk()) {
    Status s = parsed.status();
    s.withContext("%s output", what);
    return s;
  }
  *frames = std::move(parsed.value());
  return Status::ok();
}

// Where the reference is looked for when --peers is not given: $CUBOID_PEERS, then the
// build tree this executable belongs to (both are built by the same CMake project).
std::string defaultPeerPath() {
  if (const char* env = std::getenv("CUBOID_PEERS")) return env;
  char exe[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) return "";
  exe[n] = '\0';
  std::string dir(exe);
  dir = dir.substr(0, dir.rfind('/'));
  // Build tree: <build>/src/app/cuboid and <build>/bench/peers/cuboid_peers.
  for (const char* rel : {"/../../bench/peers/cuboid_peers", "/cuboid_peers"}) {
    const std::string p = dir + rel;
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return "";
}

// Median per-frame time over every scored frame (nearest rank, eval::percentile).
double medianMs(const Approach& a) { return eval::percentile(a.score.frameMs, 50); }

// The human table. A row that did not run says why instead of showing numbers, and
// without the peer no ratio is printed at all (n/a), never an invented one.
void printTable(const std::vector<Approach>& rows, const Approach& peer) {
  const double peerMedian = peer.ran ? medianMs(peer) : 0;
  std::printf("%-11s %7s %6s %5s %9s %7s %9s %9s %9s %9s %12s\n", "approach", "frames", "dets", "fp", "precision",
              "recall", "err_cm", "med_ms", "p99_ms", "mem_MiB", "speed_vs_peer");
  for (const Approach& a : rows) {
    if (!a.ran) {
      std::printf("%-11s not run: %s\n", a.name.c_str(), a.error.c_str());
      continue;
    }
    const eval::Tally& t = a.score.all;
    const std::size_t dets = t.correct + t.drifted + t.falsePositives + t.ignored;
    const double med = medianMs(a);
    char ratio[32];
    if (peer.ran && med > 0)
      std::snprintf(ratio, sizeof ratio, "%.1fx", peerMedian / med);
    else
      std::snprintf(ratio, sizeof ratio, "n/a");
    char err[32];
    if (t.errorsM.empty())
      std::snprintf(err, sizeof err, "-");
    else
      std::snprintf(err, sizeof err, "%.2f", 100.0 * t.meanErrorM());
    std::printf("%-11s %7zu %6zu %5zu %9.3f %7.3f %9s %9.3f %9.3f %9.1f %12s\n", a.name.c_str(), a.score.frames, dets,
                t.falsePositives, t.precision(), t.recall(), err, med, eval::percentile(a.score.frameMs, 99),
                a.memBytes / (1024.0 * 1024.0), ratio);
  }
  if (!peer.ran) std::printf("peer (OpenCV/PCL reference) not run: %s; no speed ratio\n", peer.error.c_str());
}

// JSON has no NaN or infinity: those print as null.
void printNumber(double v) {
  if (std::isfinite(v))
    std::printf("%.6g", v);
  else
    std::printf("null");
}

// One Tally as a JSON object (the counts behind precision and recall, so the report
// script can pool sets and distance bins correctly).
void printTallyJson(const eval::Tally& t) {
  std::printf("{\"visible\": %zu, \"correct\": %zu, \"drifted\": %zu, \"false_positives\": %zu, \"ignored\": %zu, "
              "\"precision\": ",
              t.visible, t.correct, t.drifted, t.falsePositives, t.ignored);
  printNumber(t.precision());
  std::printf(", \"recall\": ");
  printNumber(t.recall());
  std::printf(", \"mean_error_m\": ");
  if (t.errorsM.empty())
    std::printf("null");
  else
    printNumber(t.meanErrorM());
  std::printf("}");
}

// The machine-readable form for scripts/compare-report.sh: per approach the totals and
// the per-distance tallies (eval::distanceBin), plus which clock timed the frames.
void printJson(const std::vector<Approach>& rows, const Approach& peer, const std::vector<std::string>& recordings,
               bool wall) {
  const double peerMedian = peer.ran ? medianMs(peer) : 0;
  std::printf("{\"clock\": \"%s\", \"recordings\": [", wall ? "wall" : "cpu");
  for (std::size_t i = 0; i < recordings.size(); ++i) std::printf("%s\"%s\"", i ? ", " : "", recordings[i].c_str());
  std::printf("],\n \"approaches\": [");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Approach& a = rows[i];
    std::printf("%s\n  {\"name\": \"%s\", \"ran\": %s", i ? "," : "", a.name.c_str(), a.ran ? "true" : "false");
    if (!a.ran) {
      std::printf(", \"error\": \"");
      for (const char* c = a.error.c_str(); *c; ++c) {
        if (*c == '"' || *c == '\\') std::putchar('\\');
        std::putchar(*c >= 0x20 ? *c : ' ');
      }
      std::printf("\"}");
      continue;
    }
    const double med = medianMs(a);
    std::printf(", \"frames\": %zu, \"median_ms\": ", a.score.frames);
    printNumber(med);
    std::printf(", \"p99_ms\": ");
    printNumber(eval::percentile(a.score.frameMs, 99));
    std::printf(", \"mem_bytes\": ");
    printNumber(a.memBytes);
    std::printf(", \"speed_vs_peer\": ");
    if (peer.ran && med > 0)
      printNumber(peerMedian / med);
    else
      std::printf("null");
    std::printf(",\n   \"all\": ");
    printTallyJson(a.score.all);
    std::printf(",\n   \"distance\": [");
    for (int b = 0; b < eval::kDistanceBins; ++b) {
      std::printf("%s{\"bin\": \"%s\", \"tally\": ", b ? ", " : "", eval::distanceBinName(b));
      printTallyJson(a.score.perDistance[static_cast<std::size_t>(b)]);
      std::printf("}");
    }
    std::printf("]}");
  }
  std::printf("\n ]}\n");
}

}  // namespace

// Exit codes: 0 table printed (even when the peer failed: its row says so), 1 a recording,
// truth file or configuration that cannot be read, 2 usage.
int runCompare(int argc, char** argv) {
  // Step 1: arguments. Every problem is a usage error that names the argument.
  std::vector<std::string> recordings;
  const char* configPath = nullptr;
  std::string peerPath;
  bool noPeers = false, json = false, wall = false;
  int repeat = 1;
  double minRange = 0, maxRange = 1e9;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    if (std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0) {
      std::fputs(kUsage, stdout);
      return kExitOk;
    }
    if (std::strcmp(a, "--json") == 0) {
      json = true;
    } else if (std::strcmp(a, "--wall") == 0) {
      wall = true;
    } else if (std::strcmp(a, "--no-peers") == 0) {
      noPeers = true;
    } else if (std::strcmp(a, "--repeat") == 0) {
      char* end = nullptr;
      const long v = i + 1 < argc ? std::strtol(argv[i + 1], &end, 10) : 0;
      if (i + 1 >= argc || end == argv[i + 1] || *end != '\0' || v < 1 || v > 20) {
        std::fprintf(stderr, "cuboid compare: --repeat \"%s\": expected a number in 1..20\n\n%s",
                     i + 1 < argc ? argv[i + 1] : "", kUsage);
        return kExitUsage;
      }
      repeat = static_cast<int>(v);
      ++i;
    } else if (std::strcmp(a, "--range") == 0) {
      if (i + 1 >= argc || !parseDistanceRange(argv[i + 1], &minRange, &maxRange)) {
        std::fprintf(stderr, "cuboid compare: --range \"%s\": expected MIN:MAX metres, MIN < MAX\n\n%s",
                     i + 1 < argc ? argv[i + 1] : "", kUsage);
        return kExitUsage;
      }
      ++i;
    } else if (std::strcmp(a, "--peers") == 0 || std::strcmp(a, "--config") == 0) {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "cuboid compare: %s needs a value\n\n%s", a, kUsage);
        return kExitUsage;
      }
      if (a[2] == 'p')
        peerPath = argv[++i];
      else
        configPath = argv[++i];
    } else if (a[0] == '-') {
      std::fprintf(stderr, "cuboid compare: unknown option \"%s\"\n\n%s", a, kUsage);
      return kExitUsage;
    } else {
      recordings.emplace_back(a);
    }
  }
  if (recordings.empty()) {
    std::fprintf(stderr, "cuboid compare: no RECORDING given\n\n%s", kUsage);
    return kExitUsage;
  }
  if (noPeers && !peerPath.empty()) {
    std::fprintf(stderr, "cuboid compare: --peers and --no-peers exclude each other\n\n%s", kUsage);
    return kExitUsage;
  }
  for (const std::string& r : recordings) {
    if (!isDirectory(r)) {
      std::fprintf(stderr, "cuboid compare: %s: not a recording directory\n", r.c_str());
      return kExitBadInput;
    }
  }
  if (!peerPath.empty() && ::access(peerPath.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "cuboid compare: --peers %s: not an executable file\n", peerPath.c_str());
    return kExitBadInput;
  }
  Config config;
  if (!loadConfigOrReport("compare", configPath, &config)) return kExitBadInput;

  // Step 2: the approaches, each over every recording. Recordings run one after another
  // and approaches one at a time, so no two measurements share the CPU with each other.
  std::vector<Approach> rows(4);
  rows[0].name = "ours";
  rows[1].name = "color-only";
  rows[2].name = "depth-only";
  rows[3].name = "peer";
  if (!noPeers && peerPath.empty()) peerPath = defaultPeerPath();
  if (noPeers) rows[3].error = "--no-peers";
  else if (peerPath.empty()) rows[3].error = "cuboid_peers not found (build with -DCUBOID_BUILD_PEERS=ON or pass --peers)";
  for (Approach& a : rows) {
    a.ran = a.error.empty();
    a.score.minRangeM = minRange;
    a.score.maxRangeM = maxRange;
  }

  for (const std::string& dir : recordings) {
    const std::string truthPath = dir + "/truth.jsonl";
    const bool hasTruth = ::access(truthPath.c_str(), R_OK) == 0;
    Result<std::map<std::uint32_t, io::TruthFrame>> truth = loadTruth(hasTruth ? truthPath : "");
    if (!truth.isOk()) {
      std::fprintf(stderr, "cuboid compare: %s\n", truth.status().message());
      return kExitBadInput;
    }
    // Every approach sees the same recording directory and the same Config (the peer gets
    // the same --config file), so differences come from the methods, not their inputs.
    for (std::size_t k = 0; k < rows.size(); ++k) {
      Approach& a = rows[k];
      if (!a.ran) continue;
      std::fprintf(stderr, "cuboid compare: %s on %s\n", a.name.c_str(), dir.c_str());
      std::vector<io::ParsedFrame> frames;
      const Status s =
          runApproach(static_cast<int>(k), peerPath, dir.c_str(), config, configPath, wall, repeat, &frames, &a.memBytes);
      if (!s.isOk()) {
        // A recording that cannot be read stops the run; a failing peer only loses its row.
        if (k < 3) {
          std::fprintf(stderr, "cuboid compare: %s: %s\n", a.name.c_str(), s.message());
          return kExitBadInput;
        }
        a.ran = false;
        a.error = s.message();
        std::fprintf(stderr, "cuboid compare: peer: %s\n", s.message());
        continue;
      }
      scoreFrames(frames, truth.value(), hasTruth, a.score);
    }
  }

  // Step 3: the table (or JSON), speed ratios against the peer of this same run.
  if (json)
    printJson(rows, rows[3], recordings, wall);
  else
    printTable(rows, rows[3]);
  if (!json)
    std::printf("times: %s ms per frame, one core each%s\n", wall ? "wall-clock" : "process CPU",
                repeat > 1 ? (", the fastest of " + std::to_string(repeat) + " runs of each frame").c_str() : "");
  return kExitOk;
}

}  // namespace cuboid::app
