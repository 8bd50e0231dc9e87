// SPDX-License-Identifier: MIT
// PosixSys: Sys over the real system calls.
#include <dirent.h>
#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>

#include "sys.h"

namespace cuboid {
namespace {

class PosixSys final : public Sys {
public:
  int open(const char* path, int flags) override {
    const int fd = ::open(path, flags | O_CLOEXEC, 0644);
    return fd >= 0 ? fd : -errno;
  }
  int close(int fd) override { return ::close(fd) == 0 ? 0 : -errno; }
  ssize_t read(int fd, void* buf, std::size_t count) override {
    const ssize_t n = ::read(fd, buf, count);
    return n >= 0 ? n : -errno;
  }
  ssize_t write(int fd, const void* buf, std::size_t count) override {
    const ssize_t n = ::write(fd, buf, count);
    return n >= 0 ? n : -errno;
  }
  int ioctl(int fd, unsigned long request, void* arg) override {
    // Retry on EINTR, as every V4L2 client must (a signal may interrupt DQBUF).
    int r;
    do {
      r = ::ioctl(fd, request, arg);
    } while (r < 0 && errno == EINTR);
    return r >= 0 ? r : -errno;
  }
  void* mmap(std::size_t length, int prot, int flags, int fd, off_t offset, int* err) override {
    void* p = ::mmap(nullptr, length, prot, flags, fd, offset);
    if (p == MAP_FAILED) {
      if (err) *err = -errno;
      return nullptr;
    }
    if (err) *err = 0;
    return p;
  }
  int munmap(void* addr, std::size_t length) override { return ::munmap(addr, length) == 0 ? 0 : -errno; }
  int poll(struct pollfd* fds, nfds_t nfds, int timeoutMs) override {
    const int r = ::poll(fds, nfds, timeoutMs);
    return r >= 0 ? r : -errno;
  }
  std::int64_t fileSize(const char* path) override {
    struct stat st {};
    if (::stat(path, &st) != 0) return -errno;
    if (!S_ISREG(st.st_mode)) return -EISDIR;
    return static_cast<std::int64_t>(st.st_size);
  }
  int listDir(const char* path, void (*fn)(const char* name, void* ctx), void* ctx) override {
    DIR* dir = ::opendir(path);
    if (dir == nullptr) return -errno;
    while (const dirent* e = ::readdir(dir)) {
      if (std::strcmp(e->d_name, ".") == 0 || std::strcmp(e->d_name, "..") == 0) continue;
      fn(e->d_name, ctx);
    }
    ::closedir(dir);
    return 0;
  }
  int realPath(const char* path, char* buf, std::size_t size) override {
    char resolved[PATH_MAX];
    if (::realpath(path, resolved) == nullptr) return -errno;
    const std::size_t len = std::strlen(resolved);
    if (len + 1 > size) return -ENAMETOOLONG;
    std::memcpy(buf, resolved, len + 1);
    return static_cast<int>(len);
  }
  int mkdir(const char* path) override { return ::mkdir(path, 0755) == 0 ? 0 : -errno; }
  std::int64_t monotonicUs() override {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
  }
  void sleepUs(std::int64_t us) override {
    timespec ts{static_cast<time_t>(us / 1000000), static_cast<long>((us % 1000000) * 1000)};
    while (::nanosleep(&ts, &ts) != 0 && errno == EINTR) {
    }
  }
};

}  // namespace

const char* errnoName(int err) {
  switch (err < 0 ? -err : err) {
    case EPERM: return "EPERM";
    case ENOENT: return "ENOENT";
    case EINTR: return "EINTR";
    case EIO: return "EIO";
    case ENXIO: return "ENXIO";
    case EBADF: return "EBADF";
    case EAGAIN: return "EAGAIN";
    case ENOMEM: return "ENOMEM";
    case EACCES: return "EACCES";
    case EFAULT: return "EFAULT";
    case EBUSY: return "EBUSY";
    case EEXIST: return "EEXIST";
    case ENODEV: return "ENODEV";
    case ENOTDIR: return "ENOTDIR";
    case EISDIR: return "EISDIR";
    case EINVAL: return "EINVAL";
    case ENOSPC: return "ENOSPC";
    case ERANGE: return "ERANGE";
    case EPIPE: return "EPIPE";
    case EFBIG: return "EFBIG";
    case ENOTTY: return "ENOTTY";
    case ENAMETOOLONG: return "ENAMETOOLONG";
    case ENOSYS: return "ENOSYS";
    case ENOBUFS: return "ENOBUFS";
    case ETIMEDOUT: return "ETIMEDOUT";
    case EPROTO: return "EPROTO";
    case EOVERFLOW: return "EOVERFLOW";
    case ESHUTDOWN: return "ESHUTDOWN";
    default: return "E?";
  }
}

Sys& posixSys() {
  static PosixSys sys;
  return sys;
}

std::int64_t readWholeFile(Sys& sys, const char* path, void* buf, std::size_t size) {
  const int fd = sys.open(path, O_RDONLY);
  if (fd < 0) return fd;
  std::size_t total = 0;
  auto* out = static_cast<unsigned char*>(buf);
  for (;;) {
    if (total == size) {
      // Full buffer: one more byte means the file is larger than the caller allows.
      unsigned char probe;
      const ssize_t n = sys.read(fd, &probe, 1);
      sys.close(fd);
      if (n < 0) return n;
      return n == 0 ? static_cast<std::int64_t>(total) : -EFBIG;
    }
    const ssize_t n = sys.read(fd, out + total, size - total);
    if (n < 0) {
      sys.close(fd);
      return n;
    }
    if (n == 0) break;
    total += static_cast<std::size_t>(n);
  }
  sys.close(fd);
  return static_cast<std::int64_t>(total);
}

int writeWholeFile(Sys& sys, const char* path, const void* data, std::size_t size) {
  const int fd = sys.open(path, O_WRONLY | O_CREAT | O_TRUNC);
  if (fd < 0) return fd;
  const auto* in = static_cast<const unsigned char*>(data);
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = sys.write(fd, in + done, size - done);
    if (n < 0) {
      sys.close(fd);
      return static_cast<int>(n);
    }
    done += static_cast<std::size_t>(n);
  }
  return sys.close(fd);
}

}  // namespace cuboid
