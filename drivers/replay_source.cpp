// SPDX-License-Identifier: MIT
// ReplaySource: lists and pairs a recording's frame files, then decodes them frame by frame.
#include "drivers/replay_source.h"

#include <fcntl.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "io/camera_json.h"
#include "io/netpbm.h"

// ReplaySource splits its work the way STYLE.md asks: everything that can allocate or fail
// for the whole recording (listing, camera.json, buffer sizing) happens in open(); next()
// only reads one file at a time through Sys into the preallocated buffer and hands the bytes
// to the io decoders. A bad frame never stops the replay: it becomes Skipped with a message,
// because one corrupt file in a long flight recording should not hide the other frames.

namespace cuboid {
namespace detail {

bool parseFrameFileName(const char* name, std::uint32_t* number, FrameHalf* half) {
  // Exactly six decimal digits, then one of the two suffixes (../shared/RECORDING.md).
  std::uint32_t n = 0;
  for (int i = 0; i < 6; ++i) {
    if (name[i] < '0' || name[i] > '9') return false;
    n = n * 10 + static_cast<std::uint32_t>(name[i] - '0');
  }
  if (std::strcmp(name + 6, ".color.ppm") == 0) {
    *half = FrameHalf::Color;
  } else if (std::strcmp(name + 6, ".depth.pgm") == 0) {
    *half = FrameHalf::Depth;
  } else {
    return false;
  }
  *number = n;
  return true;
}

// Named codes for the errors a file replay or a recording can plausibly meet; strerror()
// is avoided because its text depends on the locale and it may allocate for translations.
const char* errnoName(int negativeErrno) {
  switch (-negativeErrno) {
    case ENOENT: return "ENOENT (no such file)";
    case EACCES: return "EACCES (permission denied)";
    case EPERM: return "EPERM (not permitted)";
    case EISDIR: return "EISDIR (not a regular file)";
    case ENOTDIR: return "ENOTDIR (not a directory)";
    case EFBIG: return "EFBIG (file too large)";
    case EIO: return "EIO (i/o error)";
    case ENOSPC: return "ENOSPC (no space left)";
    case EEXIST: return "EEXIST (exists)";
    case EROFS: return "EROFS (read-only file system)";
    case ENAMETOOLONG: return "ENAMETOOLONG (name too long)";
    case EMFILE: return "EMFILE (too many open files)";
    case ENOMEM: return "ENOMEM (out of memory)";
    case EINTR: return "EINTR (interrupted)";
    case EAGAIN: return "EAGAIN (try again)";
    default: break;
  }
  // Unknown codes: a static table of text is not worth it; the number identifies it.
  static thread_local char buf[24];
  int v = -negativeErrno;
  char digits[12];
  int k = 0;
  do {
    digits[k++] = static_cast<char>('0' + (v < 0 ? -(v % 10) : v % 10));
    v /= 10;
  } while (v != 0 && k < 11);
  std::size_t n = 0;
  for (const char* p = "errno "; *p != '\0'; ++p) buf[n++] = *p;
  if (negativeErrno > 0) buf[n++] = '-';
  while (k > 0) buf[n++] = digits[--k];
  buf[n] = '\0';
  return buf;
}

}  // namespace detail

namespace {

// camera.json is a few hundred bytes; anything past 1 MiB is not a calibration.
constexpr std::int64_t kMaxCameraJsonBytes = 1 << 20;

// What the directory listing found: every frame file (number, half) and whether truth.jsonl
// is there. Filled by collectName() through Sys::listDir's callback.
struct Listing {
  std::vector<std::pair<std::uint32_t, detail::FrameHalf>> files;
  bool hasTruth = false;
};

void collectName(const char* name, void* ctx) {
  auto* listing = static_cast<Listing*>(ctx);
  std::uint32_t number = 0;
  detail::FrameHalf half{};
  if (detail::parseFrameFileName(name, &number, &half)) {
    listing->files.emplace_back(number, half);
  } else if (std::strcmp(name, "truth.jsonl") == 0) {
    listing->hasTruth = true;
  }
}

}  // namespace

Result<std::unique_ptr<ReplaySource>> ReplaySource::open(Sys& sys, const char* dir, const ReplayOptions& options) {
  if (dir == nullptr || dir[0] == '\0') return Status::error(Errc::InvalidArgument, "recording: empty directory name");
  if (options.firstFrame > options.lastFrame)
    return Status::error(Errc::InvalidArgument, "%s: frame range %u..%u is empty", dir, options.firstFrame,
                         options.lastFrame);
  std::unique_ptr<ReplaySource> src(new ReplaySource());
  src->sys_ = &sys;
  src->dir_ = dir;

  // Step 1: camera.json, read through Sys (so tests can fake the file system) and parsed
  // from bytes; it fixes the image sizes every frame must have.
  const std::string cameraPath = src->dir_ + "/camera.json";
  const std::int64_t size = sys.fileSize(cameraPath.c_str());
  if (size < 0)
    return Status::error(size == -ENOENT ? Errc::NotFound : Errc::Io, "%s: %s", cameraPath.c_str(),
                         detail::errnoName(static_cast<int>(size)));
  if (size > kMaxCameraJsonBytes)
    return Status::error(Errc::OutOfRange, "%s: %lld bytes is too large for a calibration (limit %lld)",
                         cameraPath.c_str(), static_cast<long long>(size), static_cast<long long>(kMaxCameraJsonBytes));
  std::vector<unsigned char> text(static_cast<std::size_t>(size));
  const std::int64_t got = readWholeFile(sys, cameraPath.c_str(), text.data(), text.size());
  if (got < 0)
    return Status::error(Errc::Io, "%s: %s", cameraPath.c_str(), detail::errnoName(static_cast<int>(got)));
  Result<CameraCalibration> calib = io::parseCameraJson(ByteSpan(text.data(), static_cast<std::size_t>(got)));
  if (!calib.isOk()) {
    Status s = calib.status();
    return s.withContext("%s", cameraPath.c_str());
  }
  src->calib_ = calib.value();

  // Step 2: list the directory and pair the halves by frame number. Sorting makes the
  // replay order independent of the file system's listing order.
  Listing listing;
  const int rc = sys.listDir(dir, &collectName, &listing);
  if (rc < 0) return Status::error(rc == -ENOENT ? Errc::NotFound : Errc::Io, "%s: cannot list: %s", dir, detail::errnoName(rc));
  if (listing.files.empty())
    return Status::error(Errc::NotFound, "%s: no NNNNNN.color.ppm / NNNNNN.depth.pgm frames", dir);
  std::sort(listing.files.begin(), listing.files.end());
  const std::uint32_t minNumber = listing.files.front().first, maxNumber = listing.files.back().first;
  for (const auto& f : listing.files) {
    if (f.first < options.firstFrame || f.first > options.lastFrame) continue;
    const std::uint8_t bit = f.second == detail::FrameHalf::Color ? 1 : 2;
    if (src->numbers_.empty() || src->numbers_.back() != f.first) {
      src->numbers_.push_back(f.first);
      src->halves_.push_back(0);
    }
    src->halves_.back() = static_cast<std::uint8_t>(src->halves_.back() | bit);
  }
  if (src->numbers_.empty())
    return Status::error(Errc::NotFound, "%s: no frames in range %u..%u (the recording has %06u..%06u)", dir,
                         options.firstFrame, options.lastFrame, minNumber, maxNumber);
  if (listing.hasTruth) src->truthPath_ = src->dir_ + "/truth.jsonl";

  // Step 3: every buffer the frame loop needs, sized once from camera.json.
  const Intrinsics& c = src->calib_.color;
  const Intrinsics& d = src->calib_.depth;
  const std::size_t fileBytes = std::max(io::ppmEncodedSize(c.width, c.height), io::pgm16EncodedSize(d.width, d.height));
  src->fileBuffer_.resize(fileBytes + kHeaderSlackBytes);
  src->color_.allocate(c.width, c.height);
  src->depth_.allocate(d.width, d.height);
  src->path_.resize(src->dir_.size() + 32);
  return src;
}

// Reads one frame file whole. The buffer was sized in open() for the larger encoded image
// plus kHeaderSlackBytes, so a file that does not fit cannot be a valid frame of this
// recording (readWholeFile reports -EFBIG without reading past the buffer).
Status ReplaySource::readFile(std::uint32_t number, const char* suffix, std::size_t* bytes) {
  // Build "<dir>/NNNNNN<suffix>" in the preallocated path buffer (no std::string here).
  char* p = path_.data();
  std::memcpy(p, dir_.data(), dir_.size());
  std::size_t n = dir_.size();
  p[n++] = '/';
  for (int i = 5; i >= 0; --i, number /= 10) p[n + static_cast<std::size_t>(i)] = static_cast<char>('0' + number % 10);
  n += 6;
  const std::size_t suffixLen = std::strlen(suffix);
  std::memcpy(p + n, suffix, suffixLen + 1);

  const std::int64_t got = readWholeFile(*sys_, p, fileBuffer_.data(), fileBuffer_.size());
  if (got == -EFBIG)
    return Status::error(Errc::OutOfRange, "%s: larger than the %zu bytes camera.json's size allows", p,
                         fileBuffer_.size());
  if (got < 0) return Status::error(got == -ENOENT ? Errc::NotFound : Errc::Io, "%s: %s", p, detail::errnoName(static_cast<int>(got)));
  *bytes = static_cast<std::size_t>(got);
  return Status::ok();
}

Result<SourceState> ReplaySource::next(Frame& frame) {
  if (cursor_ >= numbers_.size()) return SourceState::End;
  const std::size_t i = cursor_++;
  const std::uint32_t number = numbers_[i];
  // Step 1: a frame is a pair; a lone half is reported, never half-processed.
  if (halves_[i] != 3) {
    const bool hasColor = (halves_[i] & 1) != 0;
    lastSkip_ = Status::error(Errc::NotFound, "%s/%06u.%s: missing (frame %06u has only its %s half)", dir_.c_str(),
                              number, hasColor ? "depth.pgm" : "color.ppm", number, hasColor ? "colour" : "depth");
    return SourceState::Skipped;
  }
  // Step 2: colour, then depth, each read into the one buffer and decoded in place.
  std::size_t bytes = 0;
  Status s = readFile(number, ".color.ppm", &bytes);
  if (s.isOk()) {
    s = io::decodePpm(ByteSpan(fileBuffer_.data(), bytes), color_.view());
    if (!s.isOk()) s.withContext("%s", path_.data());
  }
  if (s.isOk()) s = readFile(number, ".depth.pgm", &bytes);
  if (s.isOk()) {
    s = io::decodePgm16(ByteSpan(fileBuffer_.data(), bytes), depth_.view());
    if (!s.isOk()) s.withContext("%s", path_.data());
  }
  if (!s.isOk()) {
    lastSkip_ = s;
    return SourceState::Skipped;
  }
  // Step 3: hand out views of our images; they stay valid until the next call.
  frame = Frame{};
  frame.number = number;
  frame.colorFormat = ColorFormat::Rgb8;
  frame.rgb = color_.view().asConst();
  frame.depth = depth_.view().asConst();
  return SourceState::Frame;
}

}  // namespace cuboid
