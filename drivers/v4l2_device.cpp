// SPDX-License-Identifier: MIT
// V4l2Device: the V4L2 ioctl sequence of a mmap streaming client, every call through Sys.
#include "drivers/v4l2_device.h"

#include <fcntl.h>
#include <linux/usb/video.h>
#include <linux/uvcvideo.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace cuboid {

// The V4L2 calls follow the mmap streaming I/O sequence of the kernel's V4L2 API
// (Documentation/userspace-api/media/v4l/mmap.rst): S_FMT, REQBUFS, QUERYBUF + mmap,
// QBUF all, STREAMON, then poll/DQBUF/QBUF. Every call goes through Sys so FakeSys can play
// the driver; every failure becomes a Status naming the node and the ioctl.

// FourCCs are four ASCII bytes, least significant first ("Z16 " = 0x2036315A).
void fourccName(std::uint32_t code, char out[5]) {
  for (int i = 0; i < 4; ++i) {
    const auto c = static_cast<char>((code >> (8 * i)) & 0xFFu);
    out[i] = (c >= 0x20 && c < 0x7F) ? c : '.';
  }
  out[4] = '\0';
}

// uvcvideo answers ENODEV once the USB device is gone and EIO/EPROTO for transfer
// failures (D435.md 7.8, 7.9); both mean "the camera is not usable now", which the source
// turns into a reconnection. EINVAL from S_FMT/ENUM means "not offered".
Errc errcFromErrno(int negErrno) {
  switch (-negErrno) {
    case ENODEV:
    case EIO:
    case ENXIO:
    case ESHUTDOWN: return Errc::DeviceLost;
    case EBUSY: return Errc::Busy;
    case EAGAIN:
    case ETIMEDOUT: return Errc::Timeout;
    case ENOENT: return Errc::NotFound;
    case EINVAL:
    case ENOTTY: return Errc::Unsupported;
    default: return Errc::Io;
  }
}

namespace {

// Copies a fixed-size, possibly unterminated kernel string field.
template <std::size_t N, std::size_t M>
void copyField(char (&dst)[N], const std::uint8_t (&src)[M]) {
  std::size_t n = 0;
  while (n + 1 < N && n < M && src[n] != 0) {
    dst[n] = static_cast<char>(src[n]);
    ++n;
  }
  dst[n] = '\0';
}

}  // namespace

// Message shape: "v4l2 /dev/video2: REQBUFS 4: EBUSY" (STYLE.md: the caller adds context).
Status V4l2Device::fail(int negErrno, const char* what) {
  return Status::error(errcFromErrno(negErrno), "v4l2 %s: %s: %s", path_, what, errnoName(negErrno));
}

Status V4l2Device::open(const char* path) {
  close();
  std::snprintf(path_, sizeof path_, "%s", path);
  // Step 1: non-blocking, so DQBUF returns EAGAIN instead of hanging; poll() does the waiting.
  const int fd = sys_->open(path, O_RDWR | O_NONBLOCK);
  if (fd < 0) return fail(fd, "open");
  fd_ = UniqueFd(*sys_, fd);

  // Step 2: QUERYCAP. device_caps describe this node; capabilities the whole device.
  v4l2_capability cap{};
  const int r = sys_->ioctl(fd_.fd(), VIDIOC_QUERYCAP, &cap);
  if (r < 0) {
    Status s = fail(r, "QUERYCAP (not a V4L2 node?)");
    close();
    return s;
  }
  caps_ = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  copyField(card_, cap.card);
  copyField(driver_, cap.driver);
  copyField(busInfo_, cap.bus_info);
  if ((caps_ & V4L2_CAP_STREAMING) == 0) {
    close();
    return Status::error(Errc::Unsupported, "v4l2 %s: node cannot stream (caps 0x%08x)", path_, caps_);
  }
  return Status::ok();
}

// close() is also the clean-up path after an unplug: STREAMOFF and REQBUFS 0 then fail with
// ENODEV, which is ignored, but the mappings and the descriptor are still released.
void V4l2Device::close() {
  if (fd_.valid()) {
    if (streaming_ || bufferCount_ > 0) static_cast<void>(stop());
  }
  for (auto& m : maps_) m.reset();
  bufferCount_ = 0;
  streaming_ = false;
  fd_.reset();
  caps_ = 0;
}

// uvcvideo registers a metadata node after each video node (D435.md 2.1); only the
// capability bits tell them apart.
bool V4l2Device::isVideoCapture() const { return (caps_ & V4L2_CAP_VIDEO_CAPTURE) != 0; }
bool V4l2Device::isMetaCapture() const { return (caps_ & V4L2_CAP_META_CAPTURE) != 0; }

Status V4l2Device::enumModes(void (*fn)(const V4l2Mode&, void*), void* ctx, int* unknownFormats) {
  if (unknownFormats) *unknownFormats = 0;
  // Bounds keep a misbehaving driver (or fake) from looping forever.
  constexpr std::uint32_t kMaxEntries = 64;
  for (std::uint32_t fi = 0; fi < kMaxEntries; ++fi) {
    v4l2_fmtdesc fd{};
    fd.index = fi;
    fd.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    int r = sys_->ioctl(fd_.fd(), VIDIOC_ENUM_FMT, &fd);
    if (r == -EINVAL) break;  // end of the list
    if (r < 0) return fail(r, "ENUM_FMT");
    // Unknown GUIDs come through as pixelformat 0 (D435.md 7.2): not usable, skip.
    if (fd.pixelformat == 0) {
      if (unknownFormats) ++*unknownFormats;
      continue;
    }
    for (std::uint32_t si = 0; si < kMaxEntries; ++si) {
      v4l2_frmsizeenum fs{};
      fs.index = si;
      fs.pixel_format = fd.pixelformat;
      r = sys_->ioctl(fd_.fd(), VIDIOC_ENUM_FRAMESIZES, &fs);
      if (r == -EINVAL) break;
      if (r < 0) return fail(r, "ENUM_FRAMESIZES");
      if (fs.type != V4L2_FRMSIZE_TYPE_DISCRETE) break;  // uvcvideo only reports discrete sizes
      for (std::uint32_t ii = 0; ii < kMaxEntries; ++ii) {
        v4l2_frmivalenum iv{};
        iv.index = ii;
        iv.pixel_format = fd.pixelformat;
        iv.width = fs.discrete.width;
        iv.height = fs.discrete.height;
        r = sys_->ioctl(fd_.fd(), VIDIOC_ENUM_FRAMEINTERVALS, &iv);
        if (r == -EINVAL) break;
        if (r < 0) return fail(r, "ENUM_FRAMEINTERVALS");
        if (iv.type != V4L2_FRMIVAL_TYPE_DISCRETE || iv.discrete.numerator == 0) break;
        V4l2Mode m;
        m.fourcc = fd.pixelformat;
        m.width = static_cast<int>(fs.discrete.width);
        m.height = static_cast<int>(fs.discrete.height);
        // Interval is a fraction of a second; round to whole fps (uvcvideo gives 1/30 etc.).
        m.fps = static_cast<int>((iv.discrete.denominator + iv.discrete.numerator / 2) / iv.discrete.numerator);
        fn(m, ctx);
      }
    }
  }
  return Status::ok();
}

// Linear scan of the enumeration: a D435 node lists < 100 modes, and this runs at set-up only.
Result<bool> V4l2Device::supportsMode(const V4l2Mode& mode) {
  struct Ctx {
    V4l2Mode want;
    bool found = false;
  } ctx{mode};
  Status s = enumModes(
      [](const V4l2Mode& m, void* p) {
        auto* c = static_cast<Ctx*>(p);
        if (m.fourcc == c->want.fourcc && m.width == c->want.width && m.height == c->want.height &&
            m.fps == c->want.fps)
          c->found = true;
      },
      &ctx);
  if (!s.isOk()) return s;
  return ctx.found;
}

// ENUM_FMT alone: discovery uses it to tell the Z16 depth node from the IR node on the
// same interface (D435.md 2.2 step 6) without walking all sizes and rates.
Result<bool> V4l2Device::offersFormat(std::uint32_t code) {
  for (std::uint32_t fi = 0; fi < 64; ++fi) {
    v4l2_fmtdesc fd{};
    fd.index = fi;
    fd.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    const int r = sys_->ioctl(fd_.fd(), VIDIOC_ENUM_FMT, &fd);
    if (r == -EINVAL) break;
    if (r < 0) return fail(r, "ENUM_FMT");
    if (fd.pixelformat == code) return true;
  }
  return false;
}

Status V4l2Device::configure(const V4l2Mode& mode, V4l2Format* out) {
  char name[5];
  fourccName(mode.fourcc, name);
  // Step 1: S_FMT. The driver may pick the nearest mode instead of failing; we treat any
  // change as "not supported" because the detector needs exactly what was asked for.
  v4l2_format f{};
  f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  f.fmt.pix.width = static_cast<std::uint32_t>(mode.width);
  f.fmt.pix.height = static_cast<std::uint32_t>(mode.height);
  f.fmt.pix.pixelformat = mode.fourcc;
  f.fmt.pix.field = V4L2_FIELD_NONE;
  int r = sys_->ioctl(fd_.fd(), VIDIOC_S_FMT, &f);
  if (r < 0) {
    return Status::error(errcFromErrno(r), "v4l2 %s: S_FMT %s %dx%d: %s", path_, name, mode.width, mode.height,
                         errnoName(r));
  }
  if (f.fmt.pix.pixelformat != mode.fourcc || f.fmt.pix.width != static_cast<std::uint32_t>(mode.width) ||
      f.fmt.pix.height != static_cast<std::uint32_t>(mode.height)) {
    char got[5];
    fourccName(f.fmt.pix.pixelformat, got);
    return Status::error(Errc::Unsupported, "v4l2 %s: S_FMT %s %dx%d not supported (driver chose %s %ux%u)", path_,
                         name, mode.width, mode.height, got, f.fmt.pix.width, f.fmt.pix.height);
  }
  // Step 2: S_PARM sets the frame interval 1/fps.
  v4l2_streamparm p{};
  p.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  p.parm.capture.timeperframe.numerator = 1;
  p.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(mode.fps);
  r = sys_->ioctl(fd_.fd(), VIDIOC_S_PARM, &p);
  if (r < 0) return Status::error(errcFromErrno(r), "v4l2 %s: S_PARM %d fps: %s", path_, mode.fps, errnoName(r));
  const auto& tpf = p.parm.capture.timeperframe;
  if (tpf.numerator == 0 || (tpf.denominator + tpf.numerator / 2) / tpf.numerator != static_cast<std::uint32_t>(mode.fps)) {
    return Status::error(Errc::Unsupported, "v4l2 %s: %s %dx%d @%d fps not supported (driver chose %u/%u s)", path_,
                         name, mode.width, mode.height, mode.fps, tpf.numerator, tpf.denominator);
  }
  if (out) {
    out->fourcc = f.fmt.pix.pixelformat;
    out->width = static_cast<int>(f.fmt.pix.width);
    out->height = static_cast<int>(f.fmt.pix.height);
    out->bytesPerLine = f.fmt.pix.bytesperline;
    out->sizeImage = f.fmt.pix.sizeimage;
  }
  return Status::ok();
}

Status V4l2Device::requestBuffers(std::uint32_t count) {
  if (count == 0 || count > kMaxBuffers)
    return Status::error(Errc::InvalidArgument, "v4l2 %s: %u buffers requested (1..%u)", path_, count, kMaxBuffers);
  // Step 1: REQBUFS. The driver may grant fewer; fewer than asked halves the rate of a
  // D435 stream (D435.md 7.5), so that is a failure, not a warning.
  v4l2_requestbuffers rb{};
  rb.count = count;
  rb.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  rb.memory = V4L2_MEMORY_MMAP;
  int r = sys_->ioctl(fd_.fd(), VIDIOC_REQBUFS, &rb);
  if (r < 0) return Status::error(errcFromErrno(r), "v4l2 %s: REQBUFS %u: %s", path_, count, errnoName(r));
  if (rb.count < count) {
    const std::uint32_t granted = rb.count;
    v4l2_requestbuffers none{};
    none.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    none.memory = V4L2_MEMORY_MMAP;
    static_cast<void>(sys_->ioctl(fd_.fd(), VIDIOC_REQBUFS, &none));
    return Status::error(Errc::OutOfRange, "v4l2 %s: REQBUFS %u: driver granted only %u buffers", path_, count,
                         granted);
  }
  bufferCount_ = count;  // extra buffers granted beyond `count` stay unused and unmapped
  // Step 2: QUERYBUF + mmap each buffer (shared: we read what the device DMA'd).
  for (std::uint32_t i = 0; i < count; ++i) {
    v4l2_buffer b{};
    b.index = i;
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    r = sys_->ioctl(fd_.fd(), VIDIOC_QUERYBUF, &b);
    if (r < 0) {
      Status s = Status::error(errcFromErrno(r), "v4l2 %s: QUERYBUF %u: %s", path_, i, errnoName(r));
      static_cast<void>(stop());
      return s;
    }
    int err = 0;
    void* p = sys_->mmap(b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_.fd(), static_cast<off_t>(b.m.offset), &err);
    if (p == nullptr) {
      Status s = Status::error(errcFromErrno(err), "v4l2 %s: mmap buffer %u (%u bytes): %s", path_, i, b.length,
                               errnoName(err));
      static_cast<void>(stop());
      return s;
    }
    maps_[i] = MappedBuffer(*sys_, p, b.length);
  }
  return Status::ok();
}

// Every buffer is queued before STREAMON so the driver has the whole ring to fill from the
// first frame; a ring of >= 4 keeps a D435 stream at full rate (D435.md 7.5).
Status V4l2Device::start() {
  for (std::uint32_t i = 0; i < bufferCount_; ++i) CUBOID_TRY(queue(i));
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  const int r = sys_->ioctl(fd_.fd(), VIDIOC_STREAMON, &type);
  if (r < 0) return fail(r, "STREAMON");
  streaming_ = true;
  return Status::ok();
}

Status V4l2Device::stop() {
  Status result;
  if (streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    const int r = sys_->ioctl(fd_.fd(), VIDIOC_STREAMOFF, &type);
    if (r < 0) result = fail(r, "STREAMOFF");
    streaming_ = false;
  }
  // Unmap before REQBUFS 0: the kernel refuses to free buffers that are still mapped.
  for (auto& m : maps_) m.reset();
  if (bufferCount_ > 0) {
    v4l2_requestbuffers rb{};
    rb.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    rb.memory = V4L2_MEMORY_MMAP;
    const int r = sys_->ioctl(fd_.fd(), VIDIOC_REQBUFS, &rb);
    if (r < 0 && result.isOk()) result = fail(r, "REQBUFS 0");
    bufferCount_ = 0;
  }
  return result;
}

// Single-node wait (tests, tools). D435Source polls both nodes in one call instead.
Result<bool> V4l2Device::waitReadable(int timeoutMs) {
  pollfd p{};
  p.fd = fd_.fd();
  p.events = POLLIN;
  const int r = sys_->poll(&p, 1, timeoutMs);
  if (r < 0) return fail(r, "poll");
  if (r == 0) return false;
  // uvcvideo reports POLLERR after a disconnect (vb2 marks the queue in error).
  if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0)
    return Status::error(Errc::DeviceLost, "v4l2 %s: poll: device error/hang-up (revents 0x%x)", path_,
                         static_cast<unsigned>(p.revents));
  return (p.revents & POLLIN) != 0;
}

// The node is non-blocking, so "nothing ready" is EAGAIN, reported as false rather than an
// error: a spurious wake-up after poll() is normal V4L2 behaviour.
Result<bool> V4l2Device::dequeue(V4l2Buffer& out) {
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  const int r = sys_->ioctl(fd_.fd(), VIDIOC_DQBUF, &b);
  if (r == -EAGAIN) return false;
  if (r < 0) return fail(r, "DQBUF");
  if (b.index >= bufferCount_)
    return Status::error(Errc::Io, "v4l2 %s: DQBUF returned buffer %u of %u", path_, b.index, bufferCount_);
  out.index = b.index;
  out.bytesUsed = b.bytesused;
  out.sequence = b.sequence;
  out.flags = b.flags;
  // uvcvideo stamps buffers with CLOCK_MONOTONIC (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC), the
  // same clock for both nodes, so depth and colour stamps can be compared directly.
  out.timestampUs = static_cast<std::int64_t>(b.timestamp.tv_sec) * 1000000 + b.timestamp.tv_usec;
  out.data = static_cast<const unsigned char*>(maps_[b.index].data());
  out.length = maps_[b.index].length();
  return true;
}

Status V4l2Device::queue(std::uint32_t index) {
  v4l2_buffer b{};
  b.index = index;
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  const int r = sys_->ioctl(fd_.fd(), VIDIOC_QBUF, &b);
  if (r < 0) return Status::error(errcFromErrno(r), "v4l2 %s: QBUF %u: %s", path_, index, errnoName(r));
  return Status::ok();
}

// UVCIOC_CTRL_QUERY addresses an extension-unit control in the VideoControl chain of the node
// it is issued on (linux: drivers/media/usb/uvc/uvc_ctrl.c, uvc_xu_ctrl_query); for the D435 HWM
// that is the depth node, unit 3, selector 1 (D435.md 4.1).
int V4l2Device::xuQuery(std::uint8_t unit, std::uint8_t selector, std::uint8_t query, unsigned char* data,
                        std::uint16_t size) {
  uvc_xu_control_query q{};
  q.unit = unit;
  q.selector = selector;
  q.query = query;
  q.size = size;
  q.data = data;
  return sys_->ioctl(fd_.fd(), UVCIOC_CTRL_QUERY, &q);
}

}  // namespace cuboid
