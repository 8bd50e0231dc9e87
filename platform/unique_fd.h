// SPDX-License-Identifier: MIT
// UniqueFd and MappedBuffer: RAII owners of a file descriptor and an mmap'd region, over Sys.
#pragma once

#include <cstddef>
#include <utility>

#include "platform/sys.h"

namespace cuboid {

/// Owns one file descriptor opened through `sys`; closes it (through the same Sys) when
/// destroyed or reset. Move-only. fd() < 0 means "none".
class UniqueFd {
public:
  UniqueFd() = default;
  UniqueFd(Sys& sys, int fd) : sys_(&sys), fd_(fd) {}
  UniqueFd(UniqueFd&& o) noexcept : sys_(o.sys_), fd_(std::exchange(o.fd_, -1)) {}
  UniqueFd& operator=(UniqueFd&& o) noexcept {
    if (this != &o) {
      reset();
      sys_ = o.sys_;
      fd_ = std::exchange(o.fd_, -1);
    }
    return *this;
  }
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd() { reset(); }

  int fd() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  /// Closes the descriptor (errors from close are ignored: nothing can be done about them).
  void reset() {
    if (fd_ >= 0 && sys_ != nullptr) static_cast<void>(sys_->close(fd_));
    fd_ = -1;
  }

private:
  Sys* sys_ = nullptr;
  int fd_ = -1;
};

/// Owns one mapping made with Sys::mmap; unmaps it when destroyed or reset. Move-only.
class MappedBuffer {
public:
  MappedBuffer() = default;
  MappedBuffer(Sys& sys, void* addr, std::size_t length) : sys_(&sys), addr_(addr), length_(length) {}
  MappedBuffer(MappedBuffer&& o) noexcept
      : sys_(o.sys_), addr_(std::exchange(o.addr_, nullptr)), length_(std::exchange(o.length_, 0)) {}
  MappedBuffer& operator=(MappedBuffer&& o) noexcept {
    if (this != &o) {
      reset();
      sys_ = o.sys_;
      addr_ = std::exchange(o.addr_, nullptr);
      length_ = std::exchange(o.length_, 0);
    }
    return *this;
  }
  MappedBuffer(const MappedBuffer&) = delete;
  MappedBuffer& operator=(const MappedBuffer&) = delete;
  ~MappedBuffer() { reset(); }

  void* data() const { return addr_; }
  std::size_t length() const { return length_; }
  bool valid() const { return addr_ != nullptr; }
  void reset() {
    if (addr_ != nullptr && sys_ != nullptr) static_cast<void>(sys_->munmap(addr_, length_));
    addr_ = nullptr;
    length_ = 0;
  }

private:
  Sys* sys_ = nullptr;
  void* addr_ = nullptr;
  std::size_t length_ = 0;
};

}  // namespace cuboid
