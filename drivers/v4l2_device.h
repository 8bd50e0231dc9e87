// SPDX-License-Identifier: MIT
// V4l2Device: one V4L2 video node (open, formats, mmap streaming, XU queries), all through Sys.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cuboid/status.h"
#include "platform/sys.h"
#include "platform/unique_fd.h"

namespace cuboid {

/// Builds a V4L2 FourCC from its four characters ('Z','1','6',' ').
constexpr std::uint32_t fourcc(char a, char b, char c, char d) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(a)) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(b)) << 8) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(c)) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(d)) << 24);
}
constexpr std::uint32_t kFourccZ16 = fourcc('Z', '1', '6', ' ');   ///< D435 depth (D435.md 2.3)
constexpr std::uint32_t kFourccYuyv = fourcc('Y', 'U', 'Y', 'V');  ///< D435 colour
constexpr std::uint32_t kFourccGrey = fourcc('G', 'R', 'E', 'Y');  ///< left IR (Y8)
constexpr std::uint32_t kFourccY8i = fourcc('Y', '8', 'I', ' ');   ///< left+right IR

/// The FourCC as 4 printable characters + NUL into `out` ("Z16 "; '.' for unprintables).
void fourccName(std::uint32_t code, char out[5]);

/// One streaming mode: pixel format, size in pixels, frame rate in frames per second.
struct V4l2Mode {
  std::uint32_t fourcc = 0;
  int width = 0;
  int height = 0;
  int fps = 0;
};

/// What S_FMT settled on.
struct V4l2Format {
  std::uint32_t fourcc = 0;
  int width = 0, height = 0;
  std::uint32_t bytesPerLine = 0;  ///< row stride the driver uses, bytes
  std::uint32_t sizeImage = 0;     ///< bytes of one complete frame
};

/// A dequeued buffer: a view into the driver's mmap'd memory, valid until it is queued again.
struct V4l2Buffer {
  std::uint32_t index = 0;
  std::uint32_t bytesUsed = 0;   ///< payload bytes the driver filled in
  std::uint32_t sequence = 0;    ///< driver's frame counter
  std::uint32_t flags = 0;       ///< V4L2_BUF_FLAG_*; V4L2_BUF_FLAG_ERROR = damaged frame
  std::int64_t timestampUs = 0;  ///< driver timestamp (CLOCK_MONOTONIC for uvcvideo), microseconds
  const unsigned char* data = nullptr;
  std::size_t length = 0;        ///< size of the mapping, bytes
};

/// Maps a negative errno from a V4L2 call to an Errc: ENODEV/EIO/ENXIO/ESHUTDOWN -> DeviceLost,
/// EBUSY -> Busy, EAGAIN/ETIMEDOUT -> Timeout, ENOENT -> NotFound, EINVAL/ENOTTY -> Unsupported,
/// anything else -> Io.
Errc errcFromErrno(int negErrno);

/// One V4L2 capture node. Not copyable; every call returns Status with the node path and
/// the ioctl in the message ("v4l2 /dev/video2: REQBUFS 4: EBUSY"). Nothing here allocates:
/// the mappings live in a fixed array of kMaxBuffers.
class V4l2Device {
public:
  static constexpr std::uint32_t kMaxBuffers = 16;

  explicit V4l2Device(Sys& sys) : sys_(&sys) {}
  ~V4l2Device() { close(); }
  V4l2Device(const V4l2Device&) = delete;
  V4l2Device& operator=(const V4l2Device&) = delete;

  /// Opens `path` non-blocking and runs QUERYCAP. Fails with Unsupported when the node
  /// cannot stream (no V4L2_CAP_STREAMING).
  Status open(const char* path);
  /// Stops streaming, unmaps the buffers and closes the node. Safe to call twice.
  void close();
  bool isOpen() const { return fd_.valid(); }
  const char* path() const { return path_; }
  int fd() const { return fd_.fd(); }

  /// QUERYCAP results: device_caps when the driver reports them, else capabilities.
  std::uint32_t deviceCaps() const { return caps_; }
  bool isVideoCapture() const;
  bool isMetaCapture() const;
  const char* card() const { return card_; }
  const char* driver() const { return driver_; }
  const char* busInfo() const { return busInfo_; }

  /// Calls fn(mode, ctx) for every discrete format x size x interval the node offers.
  /// Entries whose pixelformat is 0 (formats the kernel does not know, D435.md 7.2) are
  /// skipped and counted in *unknownFormats when it is not null.
  Status enumModes(void (*fn)(const V4l2Mode& mode, void* ctx), void* ctx, int* unknownFormats = nullptr);
  /// True when enumModes() lists `mode` exactly.
  Result<bool> supportsMode(const V4l2Mode& mode);
  /// True when any size/rate of `fourcc` is offered (ENUM_FMT only).
  Result<bool> offersFormat(std::uint32_t fourcc);

  /// S_FMT then S_PARM. Fails with Unsupported when the driver changes the format or size,
  /// or sets a different frame rate.
  Status configure(const V4l2Mode& mode, V4l2Format* out);

  /// REQBUFS `count` mmap buffers, QUERYBUF and mmap each. Fails (and releases them) when
  /// the driver grants fewer than `count` or count > kMaxBuffers.
  Status requestBuffers(std::uint32_t count);
  std::uint32_t bufferCount() const { return bufferCount_; }
  /// Queues every buffer and STREAMON.
  Status start();
  /// STREAMOFF (returns all buffers to the driver's dequeued state) and REQBUFS 0.
  Status stop();
  bool streaming() const { return streaming_; }

  /// poll() for readability: true when a buffer can be dequeued, false on time-out.
  /// POLLERR/POLLHUP give DeviceLost.
  Result<bool> waitReadable(int timeoutMs);
  /// DQBUF. Returns false (and leaves `out` alone) when no buffer is ready (EAGAIN).
  Result<bool> dequeue(V4l2Buffer& out);
  /// QBUF of buffer `index` (which must have been dequeued).
  Status queue(std::uint32_t index);

  /// UVCIOC_CTRL_QUERY on this node (extension-unit control of the node's chain).
  /// `query` is UVC_GET_CUR, UVC_SET_CUR, ... Returns -errno (0 on success).
  int xuQuery(std::uint8_t unit, std::uint8_t selector, std::uint8_t query, unsigned char* data,
              std::uint16_t size);

private:
  Status fail(int negErrno, const char* what);

  Sys* sys_;
  UniqueFd fd_;
  char path_[64] = {};
  char card_[33] = {};
  char driver_[17] = {};
  char busInfo_[33] = {};
  std::uint32_t caps_ = 0;
  std::uint32_t bufferCount_ = 0;
  MappedBuffer maps_[kMaxBuffers];
  bool streaming_ = false;
};

}  // namespace cuboid
