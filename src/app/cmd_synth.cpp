// SPDX-License-Identifier: MIT
// cuboid synth: writes a synthetic recording (camera.json, frames, truth.jsonl) from a named scene.
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "app/commands.h"
#include "drivers/recording_writer.h"
#include "io/truth_jsonl.h"
#include "platform/sys.h"
#include "synth/scene_generator.h"

namespace cuboid::app {
namespace {

constexpr int kMaxFrames = 100000;  // six-digit frame numbers (../shared/RECORDING.md)

void printSynthUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: cuboid synth --scene NAME --frames N --seed S --out DIR [--first K] [--subpixel PX]\n"
               "                    [--white-plates FRAC] [--force]\n"
               "\n"
               "Renders a synthetic D435-like recording (../shared/RECORDING.md): camera.json,\n"
               "NNNNNN.color.ppm (640x360), NNNNNN.depth.pgm (848x480 Z16, 1 mm) and truth.jsonl.\n"
               "Each frame is an independent random scene drawn from (seed, frame number); the\n"
               "same command writes the same bytes.\n"
               "\n"
               "options:\n"
               "  --scene NAME  scene difficulty (below)\n"
               "  --frames N    number of frames, 1..%d\n"
               "  --seed S      unsigned 64-bit seed\n"
               "  --out DIR     output directory (created; parents too)\n"
               "  --first K     number of the first frame (default 0)\n"
               "  --subpixel PX stereo matching RMS in pixels, 0..1 (default 0.08, what\n"
               "                geometry.noiseRmsAt1mM describes; 0.16 doubles the depth noise)\n"
               "  --white-plates FRAC  every brick carries a magnet plate, and this share of\n"
               "                them (0..1) are white and as wide as the brick (BRICKS.md)\n"
               "  --force       write into a non-empty DIR: its camera.json, truth.jsonl and\n"
               "                NNNNNN.color.ppm/.depth.pgm files are removed first\n"
               "\n"
               "scenes:\n",
               kMaxFrames);
  for (const synth::SceneSpec& s : synth::builtinScenes()) std::fprintf(out, "  %-12s %s\n", s.name, s.summary);
  std::fprintf(out,
               "\n"
               "Every scene: bricks of the configured classes lie flat at random yaw; the camera\n"
               "is a drone (altitude and tilt from nadir per scene, random yaw and roll). Depth\n"
               "has z^2 noise (0.08 px subpixel, 50 mm baseline), occlusion bands, dropouts and\n"
               "0 below 0.17 m; colour has noise, a light gradient, white balance and 2x2\n"
               "supersampled edges. truth.jsonl: top-face centres in the depth camera frame.\n");
}

// strtoull alone accepts "-1" (as 2^64-1), leading spaces and trailing junk; a seed or a
// frame count that is silently something else would make a recording unreproducible.
bool parseUnsigned(const char* text, std::uint64_t maxValue, std::uint64_t* out) {
  if (text == nullptr || *text == '\0' || *text == '-' || *text == '+') return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || v > maxValue) return false;
  *out = v;
  return true;
}

/// mkdir -p. Returns 0 or -errno of the first failure.
// Each prefix ending at a '/' (and the whole path) is created in turn; existing ones are
// fine. Goes through the platform seam like the rest of the file access.
int makeDirs(const std::string& path) {
  for (std::size_t i = 1; i <= path.size(); ++i) {
    if (i < path.size() && path[i] != '/') continue;
    const int rc = posixSys().mkdir(path.substr(0, i).c_str());
    if (rc != 0 && rc != -EEXIST) return rc;
  }
  return 0;
}

/// A name this command writes: camera.json, truth.jsonl, NNNNNN.color.ppm, NNNNNN.depth.pgm.
// Only these names are removed by --force: they are exactly what a run writes, so a stale
// frame of an earlier, longer run cannot survive into the new recording.
bool isRecordingFile(const char* name) {
  if (std::strcmp(name, "camera.json") == 0 || std::strcmp(name, "truth.jsonl") == 0) return true;
  for (int i = 0; i < 6; ++i)
    if (name[i] < '0' || name[i] > '9') return false;
  return std::strcmp(name + 6, ".color.ppm") == 0 || std::strcmp(name + 6, ".depth.pgm") == 0;
}

struct DirListing {
  int entries = 0;
  std::vector<std::string> recordingFiles;
};

void collectEntry(const char* name, void* ctx) {
  auto* listing = static_cast<DirListing*>(ctx);
  ++listing->entries;
  if (isRecordingFile(name)) listing->recordingFiles.emplace_back(name);
}

}  // namespace

int runSynth(int argc, char** argv) {
  // Step 1: options. Every problem is a usage error (exit 2) that names the option.
  const char* sceneName = nullptr;
  const char* outDir = nullptr;
  std::uint64_t frames = 0, seed = 0, first = 0;
  bool haveFrames = false, haveSeed = false, force = false;
  double subpixel = -1;     // < 0: the scene's own
  double whitePlates = -1;  // < 0: the scene's own
  // Options may come in any order; each value-taking option consumes the next argument.
  for (int i = 1; i < argc; ++i) {
    const char* arg = argv[i];
    if (std::strcmp(arg, "--help") == 0 || std::strcmp(arg, "-h") == 0) {
      printSynthUsage(stdout);
      return kExitOk;
    }
    if (std::strcmp(arg, "--force") == 0) {
      force = true;
      continue;
    }
    const bool takesValue = std::strcmp(arg, "--scene") == 0 || std::strcmp(arg, "--frames") == 0 ||
                            std::strcmp(arg, "--seed") == 0 || std::strcmp(arg, "--out") == 0 ||
                            std::strcmp(arg, "--first") == 0 || std::strcmp(arg, "--subpixel") == 0 ||
                            std::strcmp(arg, "--white-plates") == 0;
    if (!takesValue) {
      std::fprintf(stderr, "cuboid synth: unknown option \"%s\" (see cuboid synth --help)\n", arg);
      return kExitUsage;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "cuboid synth: %s needs a value\n", arg);
      return kExitUsage;
    }
    const char* value = argv[++i];
    if (std::strcmp(arg, "--scene") == 0) {
      sceneName = value;
    } else if (std::strcmp(arg, "--out") == 0) {
      outDir = value;
    } else if (std::strcmp(arg, "--frames") == 0) {
      if (!parseUnsigned(value, kMaxFrames, &frames) || frames == 0) {
        std::fprintf(stderr, "cuboid synth: --frames \"%s\" is not a number in 1..%d\n", value, kMaxFrames);
        return kExitUsage;
      }
      haveFrames = true;
    } else if (std::strcmp(arg, "--seed") == 0) {
      if (!parseUnsigned(value, UINT64_MAX, &seed)) {
        std::fprintf(stderr, "cuboid synth: --seed \"%s\" is not an unsigned 64-bit number\n", value);
        return kExitUsage;
      }
      haveSeed = true;
    } else if (std::strcmp(arg, "--subpixel") == 0 || std::strcmp(arg, "--white-plates") == 0) {
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(value, &end);
      if (errno != 0 || end == value || *end != '\0' || !(v >= 0 && v <= 1)) {
        std::fprintf(stderr, "cuboid synth: %s \"%s\" is not a number in 0..1\n", arg, value);
        return kExitUsage;
      }
      (std::strcmp(arg, "--subpixel") == 0 ? subpixel : whitePlates) = v;
    } else {
      if (!parseUnsigned(value, kMaxFrames - 1, &first)) {
        std::fprintf(stderr, "cuboid synth: --first \"%s\" is not a number in 0..%d\n", value, kMaxFrames - 1);
        return kExitUsage;
      }
    }
  }
  const char* missing = sceneName == nullptr ? "--scene" : !haveFrames ? "--frames" : !haveSeed ? "--seed"
                        : outDir == nullptr ? "--out" : nullptr;
  if (missing != nullptr) {
    std::fprintf(stderr, "cuboid synth: missing %s (see cuboid synth --help)\n", missing);
    return kExitUsage;
  }
  // An unknown scene lists the valid names, so the user need not open --help.
  const synth::SceneSpec* spec = synth::findScene(sceneName);
  if (spec == nullptr) {
    std::fprintf(stderr, "cuboid synth: unknown scene \"%s\"; scenes:", sceneName);
    for (const synth::SceneSpec& s : synth::builtinScenes()) std::fprintf(stderr, " %s", s.name);
    std::fprintf(stderr, "\n");
    return kExitUsage;
  }
  if (first + frames > static_cast<std::uint64_t>(kMaxFrames)) {
    std::fprintf(stderr, "cuboid synth: --first %llu + --frames %llu passes frame %d (six digits)\n",
                 static_cast<unsigned long long>(first), static_cast<unsigned long long>(frames), kMaxFrames - 1);
    return kExitUsage;
  }

  // Step 2: the output directory: created, or empty, or cleared of recording files with
  // --force (other files are left alone, so a typo cannot wipe unrelated data).
  const std::string dir = outDir;
  if (const int rc = makeDirs(dir); rc != 0) {
    std::fprintf(stderr, "cuboid synth: cannot create %s: %s\n", dir.c_str(), std::strerror(-rc));
    return kExitBadInput;
  }
  DirListing listing;
  if (const int rc = posixSys().listDir(dir.c_str(), collectEntry, &listing); rc != 0) {
    std::fprintf(stderr, "cuboid synth: cannot list %s: %s\n", dir.c_str(), std::strerror(-rc));
    return kExitBadInput;
  }
  if (listing.entries > 0) {
    if (!force) {
      std::fprintf(stderr, "cuboid synth: %s is not empty (%d entries); use --force to overwrite\n", dir.c_str(),
                   listing.entries);
      return kExitBadInput;
    }
    for (const std::string& name : listing.recordingFiles) {
      const std::string path = dir + "/" + name;
      if (std::remove(path.c_str()) != 0) {
        std::fprintf(stderr, "cuboid synth: cannot remove %s: %s\n", path.c_str(), std::strerror(errno));
        return kExitBadInput;
      }
    }
  }

  // Step 3: the recording, through the project's RecordingWriter (camera.json first, then
  // each frame's pair and its truth line). The images are sized once and reused.
  synth::SceneSpec chosen = *spec;
  if (subpixel >= 0) chosen.subpixel = subpixel;
  if (whitePlates >= 0) {
    chosen.magnetProb = 1.0;
    chosen.whitePlateProb = whitePlates;
  }
  synth::SceneGenerator generator(chosen, seed);
  Result<std::unique_ptr<RecordingWriter>> writer = RecordingWriter::create(posixSys(), dir.c_str(), generator.calibration());
  if (!writer.isOk()) {
    std::fprintf(stderr, "cuboid synth: %s\n", writer.status().message());
    return kExitBadInput;
  }
  Image<Rgb8> color(synth::kColorWidth, synth::kColorHeight);
  Image<std::uint16_t> depth(synth::kDepthWidth, synth::kDepthHeight);
  io::TruthFrame truth;
  int bricks = 0, visible = 0;
  for (std::uint64_t k = 0; k < frames; ++k) {
    const auto number = static_cast<std::uint32_t>(first + k);
    Status st = generator.render(number, color.view(), depth.view(), truth);
    if (st.isOk()) st = writer.value()->writeFrame(number, color.view().asConst(), depth.view().asConst());
    if (st.isOk()) st = writer.value()->appendTruth(truth);
    if (!st.isOk()) {
      std::fprintf(stderr, "cuboid synth: frame %u: %s\n", number, st.message());
      return kExitBadInput;
    }
    // Counted for the summary line on stderr (stdout stays empty, as for every command).
    for (const io::TruthBrick& b : truth.bricks) {
      ++bricks;
      visible += b.visible ? 1 : 0;
    }
  }
  if (Status st = writer.value()->close(); !st.isOk()) {
    std::fprintf(stderr, "cuboid synth: %s\n", st.message());
    return kExitBadInput;
  }
  std::fprintf(stderr, "cuboid synth: wrote %llu frames of scene %s (seed %llu) to %s: %d bricks, %d visible\n",
               static_cast<unsigned long long>(frames), spec->name, static_cast<unsigned long long>(seed), dir.c_str(),
               bricks, visible);
  return kExitOk;
}

}  // namespace cuboid::app
