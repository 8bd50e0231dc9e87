// SPDX-License-Identifier: MIT
// RecordingWriter: camera.json, Netpbm frame pairs and truth.jsonl, all through Sys.
#include "drivers/recording_writer.h"

#include <fcntl.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "drivers/replay_source.h"
#include "io/camera_json.h"
#include "io/netpbm.h"

// The writer is the mirror of ReplaySource: it produces exactly the files ReplaySource and
// any Netpbm tool read (minimal headers, big-endian depth), and it checks each call against
// camera.json and frame order first, so a wrong call fails loudly instead of leaving a
// recording that replays with skipped frames. All file access goes through Sys.

namespace cuboid {
namespace {

// The first frame file found in an existing directory, for the "already holds" error.
struct ExistingFrame {
  bool found = false;
  char name[64] = {};
};

void findFrameFile(const char* name, void* ctx) {
  auto* e = static_cast<ExistingFrame*>(ctx);
  std::uint32_t number = 0;
  detail::FrameHalf half{};
  if (!e->found && detail::parseFrameFileName(name, &number, &half)) {
    e->found = true;
    std::strncpy(e->name, name, sizeof e->name - 1);
  }
}

}  // namespace

Result<std::unique_ptr<RecordingWriter>> RecordingWriter::create(Sys& sys, const char* dir,
                                                                 const CameraCalibration& calib) {
  if (dir == nullptr || dir[0] == '\0') return Status::error(Errc::InvalidArgument, "recording: empty directory name");
  Status valid = validateCalibration(calib);
  if (!valid.isOk()) return valid.withContext("%s: calibration", dir);

  // Step 1: the directory. An existing one is fine unless it already holds frames.
  const int rc = sys.mkdir(dir);
  if (rc < 0 && rc != -EEXIST) return Status::error(Errc::Io, "%s: mkdir: %s", dir, detail::errnoName(rc));
  if (rc == -EEXIST) {
    ExistingFrame existing;
    const int lr = sys.listDir(dir, &findFrameFile, &existing);
    if (lr < 0) return Status::error(Errc::Io, "%s: cannot list: %s", dir, detail::errnoName(lr));
    if (existing.found)
      return Status::error(Errc::InvalidArgument, "%s: already holds a recording (%s); use an empty directory", dir,
                           existing.name);
  }

  std::unique_ptr<RecordingWriter> w(new RecordingWriter());
  w->sys_ = &sys;
  w->dir_ = dir;
  w->calib_ = calib;

  // Step 2: camera.json first, so even an interrupted recording is replayable.
  const std::string cameraPath = w->dir_ + "/camera.json";
  const std::string text = io::writeCameraJson(calib);
  const int wr = writeWholeFile(sys, cameraPath.c_str(), text.data(), text.size());
  if (wr < 0) return Status::error(Errc::Io, "%s: %s", cameraPath.c_str(), detail::errnoName(wr));

  // Step 3: buffers for the frame loop, sized once.
  const Intrinsics& c = calib.color;
  const Intrinsics& d = calib.depth;
  w->buffer_.resize(std::max(io::ppmEncodedSize(c.width, c.height), io::pgm16EncodedSize(d.width, d.height)));
  w->path_.resize(w->dir_.size() + 32);
  return w;
}

RecordingWriter::~RecordingWriter() { (void)close(); }

// "<dir>/NNNNNN<suffix>" in the preallocated path buffer (no std::string per frame).
const char* RecordingWriter::framePath(std::uint32_t number, const char* suffix) {
  char* p = path_.data();
  std::memcpy(p, dir_.data(), dir_.size());
  std::size_t n = dir_.size();
  p[n++] = '/';
  for (int i = 5; i >= 0; --i, number /= 10) p[n + static_cast<std::size_t>(i)] = static_cast<char>('0' + number % 10);
  n += 6;
  std::memcpy(p + n, suffix, std::strlen(suffix) + 1);
  return p;
}

// Writes the first `bytes` of the encode buffer to `path` (created or truncated).
Status RecordingWriter::writeBuffer(const char* path, std::size_t bytes) {
  const int rc = writeWholeFile(*sys_, path, buffer_.data(), bytes);
  if (rc < 0) return Status::error(Errc::Io, "%s: %s", path, detail::errnoName(rc));
  return Status::ok();
}

Status RecordingWriter::writeFrame(std::uint32_t number, const ImageView<const Rgb8>& rgb,
                                   const ImageView<const std::uint16_t>& depth) {
  // Step 1: checks, so a wrong call never writes a file ReplaySource would reject.
  if (number > 999999)
    return Status::error(Errc::OutOfRange, "%s: frame number %u has more than six digits", dir_.c_str(), number);
  if (static_cast<std::int64_t>(number) <= lastFrame_)
    return Status::error(Errc::InvalidArgument, "%s: frame %06u does not follow frame %06lld", dir_.c_str(), number,
                         static_cast<long long>(lastFrame_));
  if (rgb.empty() || depth.empty())
    return Status::error(Errc::InvalidArgument, "%s: frame %06u: empty %s image", dir_.c_str(), number,
                         rgb.empty() ? "colour" : "depth");
  if (rgb.width != calib_.color.width || rgb.height != calib_.color.height)
    return Status::error(Errc::InvalidArgument, "%s: frame %06u: colour image %dx%d differs from camera.json color %dx%d",
                         dir_.c_str(), number, rgb.width, rgb.height, calib_.color.width, calib_.color.height);
  if (depth.width != calib_.depth.width || depth.height != calib_.depth.height)
    return Status::error(Errc::InvalidArgument, "%s: frame %06u: depth image %dx%d differs from camera.json depth %dx%d",
                         dir_.c_str(), number, depth.width, depth.height, calib_.depth.width, calib_.depth.height);

  // Step 2: encode each half into the one buffer and write it.
  const MutableByteSpan out(buffer_.data(), buffer_.size());
  const std::size_t colorBytes = io::encodePpm(rgb, out);
  CUBOID_TRY(writeBuffer(framePath(number, ".color.ppm"), colorBytes));
  const std::size_t depthBytes = io::encodePgm16(depth, out);
  CUBOID_TRY(writeBuffer(framePath(number, ".depth.pgm"), depthBytes));
  lastFrame_ = number;
  ++framesWritten_;
  return Status::ok();
}

// truth.jsonl stays open between calls so each frame costs one write, not open+write+close;
// EINTR is retried and a short write continues where it stopped.
Status RecordingWriter::appendTruth(const io::TruthFrame& frame) {
  if (static_cast<std::int64_t>(frame.frame) <= lastTruthFrame_)
    return Status::error(Errc::InvalidArgument, "%s/truth.jsonl: frame %u does not follow frame %lld", dir_.c_str(),
                         frame.frame, static_cast<long long>(lastTruthFrame_));
  const std::string path = dir_ + "/truth.jsonl";
  if (truthFd_ < 0) {
    const int fd = sys_->open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC);
    if (fd < 0) return Status::error(Errc::Io, "%s: %s", path.c_str(), detail::errnoName(fd));
    truthFd_ = fd;
  }
  const std::string line = io::writeTruthLine(frame);
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = sys_->write(truthFd_, line.data() + done, line.size() - done);
    if (n == -EINTR) continue;
    if (n < 0) return Status::error(Errc::Io, "%s: %s", path.c_str(), detail::errnoName(static_cast<int>(n)));
    if (n == 0) return Status::error(Errc::Io, "%s: write made no progress", path.c_str());
    done += static_cast<std::size_t>(n);
  }
  lastTruthFrame_ = frame.frame;
  return Status::ok();
}

// The fd is forgotten even when close fails: retrying close on Linux is wrong (the fd may
// already be reused), so the error is reported once.
Status RecordingWriter::close() {
  if (truthFd_ < 0) return Status::ok();
  const int rc = sys_->close(truthFd_);
  truthFd_ = -1;
  if (rc < 0) return Status::error(Errc::Io, "%s/truth.jsonl: close: %s", dir_.c_str(), detail::errnoName(rc));
  return Status::ok();
}

}  // namespace cuboid
