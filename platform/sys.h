// SPDX-License-Identifier: MIT
// Sys: the one seam between cuboid and the operating system (files, ioctl, mmap, poll, clock).
#pragma once

#include <cstddef>
#include <cstdint>

#include <poll.h>
#include <sys/types.h>

namespace cuboid {

/// Every system call the drivers and the replay source make goes through a Sys, so tests
/// can swap in a fake that answers like a device or a file system. Calls return what the
/// syscall returns, or -errno on failure (never set errno, never log). They do not allocate.
class Sys {
public:
  virtual ~Sys() = default;

  virtual int open(const char* path, int flags) = 0;  ///< fd >= 0 or -errno
  virtual int close(int fd) = 0;
  virtual ssize_t read(int fd, void* buf, std::size_t count) = 0;
  virtual ssize_t write(int fd, const void* buf, std::size_t count) = 0;
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  /// Maps `length` bytes of fd at `offset`; returns the address or nullptr (and *err = -errno).
  virtual void* mmap(std::size_t length, int prot, int flags, int fd, off_t offset, int* err) = 0;
  virtual int munmap(void* addr, std::size_t length) = 0;
  virtual int poll(struct pollfd* fds, nfds_t nfds, int timeoutMs) = 0;
  /// Size of a regular file in bytes, or -errno.
  virtual std::int64_t fileSize(const char* path) = 0;
  /// Lists the entries of a directory (not "." or ".."), calling `fn(name, ctx)` for each;
  /// returns 0 or -errno.
  virtual int listDir(const char* path, void (*fn)(const char* name, void* ctx), void* ctx) = 0;
  /// readlink/realpath-style resolution of `path` into buf (NUL-terminated); length or -errno.
  virtual int realPath(const char* path, char* buf, std::size_t size) = 0;
  virtual int mkdir(const char* path) = 0;  ///< 0, or -errno (-EEXIST when present)
  /// Monotonic clock, microseconds.
  virtual std::int64_t monotonicUs() = 0;
  /// Sleeps for `us` microseconds.
  virtual void sleepUs(std::int64_t us) = 0;
};

/// The real operating system.
Sys& posixSys();

/// Symbolic name of an errno value given as either errno or -errno ("ENODEV", "EAGAIN"),
/// or "E?" for one not in the table. For messages such as "v4l2: REQBUFS 4: EBUSY".
const char* errnoName(int err);

/// Reads a whole file into `buf` (at most `size` bytes). Returns the byte count, or -errno;
/// -EFBIG when the file is larger than `size`.
std::int64_t readWholeFile(Sys& sys, const char* path, void* buf, std::size_t size);

/// Writes `size` bytes to `path` (created or truncated). Returns 0 or -errno.
int writeWholeFile(Sys& sys, const char* path, const void* data, std::size_t size);

}  // namespace cuboid
