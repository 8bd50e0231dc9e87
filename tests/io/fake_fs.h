// SPDX-License-Identifier: MIT
// FakeFs: an in-memory file system behind the Sys seam, with injectable errors.
#pragma once

#include <fcntl.h>

#include <cerrno>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "platform/sys.h"

namespace cuboid::test {

/// Files live in a map from path to bytes; directories are path prefixes. listDir() reports
/// names in REVERSE order, so code that forgets to sort is caught. `readError[path]` makes
/// every read of that file fail with that -errno; `shortReads` returns at most 7 bytes a
/// read (readers must loop). Device calls answer -ENOSYS.
class FakeFs final : public Sys {
public:
  std::map<std::string, std::vector<unsigned char>> files;
  std::map<std::string, int> readError;
  std::vector<std::string> dirs;
  bool shortReads = false;

  void put(const std::string& path, const std::string& text) { files[path].assign(text.begin(), text.end()); }

  int open(const char* path, int flags) override {
    auto it = files.find(path);
    if ((flags & O_CREAT) != 0) {
      if (it == files.end() || (flags & O_TRUNC) != 0) files[path].clear();
    } else if (it == files.end()) {
      return -ENOENT;
    }
    open_.push_back({path, 0});
    return static_cast<int>(open_.size()) + 2;
  }
  int close(int fd) override {
    if (!valid(fd)) return -EBADF;
    open_[idx(fd)].path.clear();
    return 0;
  }
  ssize_t read(int fd, void* buf, std::size_t count) override {
    if (!valid(fd)) return -EBADF;
    OpenFile& f = open_[idx(fd)];
    auto err = readError.find(f.path);
    if (err != readError.end()) return err->second;
    const std::vector<unsigned char>& data = files[f.path];
    std::size_t n = f.offset < data.size() ? data.size() - f.offset : 0;
    if (n > count) n = count;
    if (shortReads && n > 7) n = 7;
    if (n > 0) std::memcpy(buf, data.data() + f.offset, n);
    f.offset += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(int fd, const void* buf, std::size_t count) override {
    if (!valid(fd)) return -EBADF;
    const auto* p = static_cast<const unsigned char*>(buf);
    files[open_[idx(fd)].path].insert(files[open_[idx(fd)].path].end(), p, p + count);
    return static_cast<ssize_t>(count);
  }
  int ioctl(int, unsigned long, void*) override { return -ENOSYS; }
  void* mmap(std::size_t, int, int, int, off_t, int* err) override {
    if (err != nullptr) *err = -ENOSYS;
    return nullptr;
  }
  int munmap(void*, std::size_t) override { return -ENOSYS; }
  int poll(struct pollfd*, nfds_t, int) override { return -ENOSYS; }
  std::int64_t fileSize(const char* path) override {
    auto it = files.find(path);
    return it == files.end() ? -ENOENT : static_cast<std::int64_t>(it->second.size());
  }
  int listDir(const char* path, void (*fn)(const char* name, void* ctx), void* ctx) override {
    const std::string prefix = std::string(path) + "/";
    bool isDir = false;
    for (const std::string& d : dirs) isDir = isDir || d == path;
    std::vector<std::string> names;
    for (const auto& f : files) {
      if (f.first.compare(0, prefix.size(), prefix) == 0 && f.first.find('/', prefix.size()) == std::string::npos) {
        names.push_back(f.first.substr(prefix.size()));
        isDir = true;
      }
    }
    if (!isDir) return -ENOENT;
    for (auto it = names.rbegin(); it != names.rend(); ++it) fn(it->c_str(), ctx);
    return 0;
  }
  int realPath(const char*, char*, std::size_t) override { return -ENOSYS; }
  int mkdir(const char* path) override {
    for (const std::string& d : dirs)
      if (d == path) return -EEXIST;
    dirs.emplace_back(path);
    return 0;
  }
  std::int64_t monotonicUs() override { return 0; }
  void sleepUs(std::int64_t) override {}

private:
  struct OpenFile {
    std::string path;
    std::size_t offset;
  };
  std::size_t idx(int fd) const { return static_cast<std::size_t>(fd - 3); }
  bool valid(int fd) const { return fd >= 3 && idx(fd) < open_.size() && !open_[idx(fd)].path.empty(); }
  std::vector<OpenFile> open_;
};

}  // namespace cuboid::test
