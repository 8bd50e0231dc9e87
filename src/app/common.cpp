// SPDX-License-Identifier: MIT
// Shared set-up of the subcommands.
#include "app/common.h"

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstdio>
#include <cstring>

#include "io/config_json.h"
#include "platform/sys.h"

namespace cuboid::app {

bool isDirectory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string bundledSampleDir() {
  // Installed: <prefix>/bin/cuboid and <prefix>/share/cuboid/sample.
  char exe[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    exe[n] = '\0';
    std::string dir(exe);
    dir = dir.substr(0, dir.rfind('/'));
    const std::string installed = dir + "/../share/cuboid/sample";
    if (isDirectory(installed)) return installed;
  }
  // Built from a source tree: the fixtures there.
  const std::string source = std::string(CUBOID_SOURCE_DIR) + "/fixtures/sample";
  if (isDirectory(source)) return source;
  return "";
}

Result<Config> loadConfig(const char* path) {
  if (path == nullptr) return Config::defaults();
  Sys& sys = posixSys();
  const std::int64_t size = sys.fileSize(path);
  if (size < 0) return Status::error(Errc::NotFound, "%s: cannot read: %s", path, std::strerror(static_cast<int>(-size)));
  if (size > (1 << 20)) return Status::error(Errc::OutOfRange, "%s: %lld bytes, a configuration is at most 1 MiB", path, static_cast<long long>(size));
  std::string text(static_cast<std::size_t>(size), '\0');
  const std::int64_t got = readWholeFile(sys, path, text.data(), text.size());
  if (got < 0) return Status::error(Errc::Io, "%s: cannot read: %s", path, std::strerror(static_cast<int>(-got)));
  Result<Config> config = io::parseConfigJson(ByteSpan(reinterpret_cast<const unsigned char*>(text.data()), static_cast<std::size_t>(got)));
  if (!config.isOk()) {
    Status s = config.status();
    s.withContext("%s", path);
    return s;
  }
  return config;
}

bool parseDistanceRange(const char* text, double* minM, double* maxM) {
  char* end = nullptr;
  const double lo = std::strtod(text, &end);
  const double hi = (end != text && *end == ':') ? std::strtod(end + 1, &end) : -1;
  if (*end != '\0' || !(lo >= 0 && hi > lo)) return false;
  *minM = lo;
  *maxM = hi;
  return true;
}

Result<FrameRange> parseFrameRange(const char* text) {
  FrameRange r;
  const char* colon = std::strchr(text, ':');
  if (colon == nullptr) return Status::error(Errc::InvalidArgument, "--frames \"%s\": expected A:B", text);
  auto number = [&](const char* begin, const char* end, std::uint32_t* out) -> bool {
    if (begin == end) return true;
    unsigned long long v = 0;
    for (const char* c = begin; c < end; ++c) {
      if (*c < '0' || *c > '9') return false;
      v = v * 10 + static_cast<unsigned>(*c - '0');
      if (v > 999999) return false;
    }
    *out = static_cast<std::uint32_t>(v);
    return true;
  };
  if (!number(text, colon, &r.first) || !number(colon + 1, text + std::strlen(text), &r.last))
    return Status::error(Errc::InvalidArgument, "--frames \"%s\": A and B must be frame numbers 0..999999", text);
  if (r.first > r.last) return Status::error(Errc::InvalidArgument, "--frames \"%s\": A is after B", text);
  return r;
}

// detect, eval and bench take --config and --frames the same way; only how each one words a
// missing or bad value differs (its own usage text), so that part is left to the caller.
RunOption parseRunOption(int argc, char** argv, int& i, RunOptions& opt, Status* error) {
  const char* a = argv[i];
  const bool isConfig = std::strcmp(a, "--config") == 0;
  if (!isConfig && std::strcmp(a, "--frames") != 0) return RunOption::NotMine;
  // A missing value leaves i alone, so the caller can still name argv[i] in its message.
  if (i + 1 >= argc) return RunOption::MissingValue;
  const char* v = argv[++i];
  if (isConfig) {
    opt.configPath = v;
    return RunOption::Taken;
  }
  Result<FrameRange> r = parseFrameRange(v);
  if (!r.isOk()) {
    *error = r.status();
    return RunOption::BadValue;
  }
  opt.range = r.value();
  return RunOption::Taken;
}

// Every command reports a configuration it cannot use in one line that names the file,
// line and key (loadConfig's message), prefixed by the command.
bool loadConfigOrReport(const char* command, const char* path, Config* out) {
  Result<Config> config = loadConfig(path);
  if (!config.isOk()) {
    std::fprintf(stderr, "cuboid %s: %s\n", command, config.status().message());
    return false;
  }
  *out = std::move(config.value());
  return true;
}

// The replay source is opened with the command's frame range, so a range outside the
// recording is reported here, naming the directory and the numbers it has.
std::unique_ptr<ReplaySource> openRecording(const RunSetup& setup, const std::string& dir) {
  ReplayOptions ro;
  ro.firstFrame = setup.range.first;
  ro.lastFrame = setup.range.last;
  Result<std::unique_ptr<ReplaySource>> src = ReplaySource::open(posixSys(), dir.c_str(), ro);
  if (!src.isOk()) {
    std::fprintf(stderr, "cuboid %s: %s\n", setup.command, src.status().message());
    return nullptr;
  }
  return std::move(src.value());
}

std::unique_ptr<Detector> createDetector(const RunSetup& setup, const std::string& dir, const Config& config,
                                         const CameraCalibration& calib) {
  // Validation of config and calibration happens in the factory (Detector::create or an
  // ablation); its message names the key or field.
  Result<std::unique_ptr<Detector>> det = setup.factory(config, calib);
  if (!det.isOk()) {
    if (setup.detectorErrorNamesRecording)
      std::fprintf(stderr, "cuboid %s: %s: %s\n", setup.command, dir.c_str(), det.status().message());
    else
      std::fprintf(stderr, "cuboid %s: %s\n", setup.command, det.status().message());
    return nullptr;
  }
  return std::move(det.value());
}

bool openRecordingAndDetector(const RunSetup& setup, const std::string& dir, const Config& config, RecordingRun& out) {
  // The detector is sized from the recording's camera.json, so the recording comes first.
  out.source = openRecording(setup, dir);
  if (!out.source) return false;
  out.detector = createDetector(setup, dir, config, out.source->calibration());
  return out.detector != nullptr;
}

NextFrame nextFrame(const char* command, FrameSource& source, Frame& frame, const char* failLead,
                    const char* skipLead) {
  Result<SourceState> state = source.next(frame);
  if (!state.isOk()) {
    std::fprintf(stderr, "%scuboid %s: %s\n", failLead, command, state.status().message());
    return NextFrame::Failed;
  }
  if (state.value() == SourceState::End) return NextFrame::End;
  // A skipped frame is reported and the run goes on (exit 0): one bad file must not cost
  // the rest of a recording.
  if (state.value() == SourceState::Skipped) {
    std::fprintf(stderr, "%scuboid %s: skipped: %s\n", skipLead, command, source.lastSkip().message());
    return NextFrame::Skipped;
  }
  return NextFrame::Ready;
}

Result<long> parsePositive(const char* option, const char* text, long max) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || v <= 0 || v > max)
    return Status::error(Errc::InvalidArgument, "%s \"%s\": expected a whole number 1..%ld", option, text, max);
  return v;
}

Status makeDirectories(const std::string& path) {
  std::string partial;
  for (std::size_t i = 0; i <= path.size(); ++i) {
    if (i == path.size() || path[i] == '/') {
      if (!partial.empty() && !isDirectory(partial) && ::mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST)
        return Status::error(Errc::Io, "cannot create %s: %s", partial.c_str(), std::strerror(errno));
    }
    if (i < path.size()) partial += path[i];
  }
  return Status::ok();
}

std::size_t peakRssBytes() {
  struct rusage ru {};
  ::getrusage(RUSAGE_SELF, &ru);
  return static_cast<std::size_t>(ru.ru_maxrss) * 1024;  // Linux reports kilobytes
}

}  // namespace cuboid::app
