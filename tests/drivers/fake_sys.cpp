// SPDX-License-Identifier: MIT
// FakeSys: an in-memory D435 under uvcvideo. Mode lists from D435.md 2.4 (USB3) and 1 (USB2);
// HWM replies from fixtures/devices/ (built by writeD435Fixture from D435.md sec. 4 and 6).
#include "fake_sys.h"

#include <fcntl.h>
#include <linux/usb/video.h>
#include <linux/uvcvideo.h>
#include <linux/videodev2.h>
#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "drivers/d435_calibration.h"
#include "drivers/d435_hwm.h"
#include "drivers/v4l2_device.h"

namespace cuboid::fake {
namespace {

constexpr int kMaxBuffers = 16;
constexpr off_t kOffsetStep = 1 << 24;  // QUERYBUF m.offset of buffer i = i * step

struct Size {
  int w, h;
  int fps[6];  // 0-terminated
};

// D435.md 2.4 (USB3, from librealsense's D435i device model).
const Size kDepthUsb3[] = {{1280, 720, {30, 15, 6}},         {848, 480, {90, 60, 30, 15, 6}},
                           {848, 100, {300, 100}},           {640, 480, {90, 60, 30, 15, 6}},
                           {640, 360, {90, 60, 30, 15, 6}},  {480, 270, {90, 60, 30, 15, 6}},
                           {424, 240, {90, 60, 30, 15, 6}},  {256, 144, {300, 90}}};
// D435.md 1 (lrs#4962, FW 5.11.15 on USB 2.1): no 848x480, 1280x720 only @6.
const Size kDepthUsb2[] = {{1280, 720, {6}}, {640, 480, {30, 15, 6}}, {480, 270, {60, 30, 15, 6}},
                           {424, 240, {60, 30, 15, 6}}};
const Size kColorUsb3[] = {{1920, 1080, {30, 15, 6}},       {1280, 720, {30, 15, 6}},       {960, 540, {60, 30, 15, 6}},
                           {848, 480, {60, 30, 15, 6}},     {640, 480, {60, 30, 15, 6}},    {640, 360, {60, 30, 15, 6}},
                           {424, 240, {60, 30, 15, 6}},     {320, 240, {60, 30, 6}},        {320, 180, {60, 30, 6}}};
// Constructed (no source lists USB2 colour modes): 640x480 up to 30, 1280x720 only @6.
const Size kColorUsb2[] = {{1280, 720, {6}}, {640, 480, {30, 15, 6}}, {424, 240, {30, 15, 6}}, {320, 240, {30, 6}}};

template <std::size_t N>
Span<const Size> span(const Size (&a)[N]) {
  return Span<const Size>(a, N);
}

bool isMeta(Role r) { return r == Role::DepthMeta || r == Role::IrMeta || r == Role::ColorMeta; }

// Formats a node offers, in ENUM_FMT order; 0 = a GUID the kernel does not know (D435.md 7.2).
int formatsOf(Role r, std::uint32_t out[4]) {
  switch (r) {
    case Role::Depth:
      out[0] = 0;  // Microsoft D16 GUID shows up unknown on unpatched kernels
      out[1] = kFourccZ16;
      return 2;
    case Role::Ir:
      out[0] = kFourccGrey;
      out[1] = kFourccY8i;
      out[2] = 0;
      return 3;
    case Role::Color:
      out[0] = kFourccYuyv;
      return 1;
    default: return 0;
  }
}

std::uint32_t getU32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
void putU32(unsigned char* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<unsigned char>((v >> (8 * i)) & 0xFF);
}

std::uint64_t hwmKey(std::uint32_t op, std::uint32_t p1) { return (static_cast<std::uint64_t>(op) << 32) | p1; }

// Small deterministic hash for texture/noise (splitmix64 finaliser).
std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::uint8_t clamp8(int v) { return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v)); }

}  // namespace

void rgbPairToYuyv(const unsigned char a[3], const unsigned char b[3], unsigned char out[4]) {
  // BT.601 studio swing, integer form (the inverse of the 298/409/100/208/516 decoder).
  auto y = [](const unsigned char* p) { return clamp8(((66 * p[0] + 129 * p[1] + 25 * p[2] + 128) >> 8) + 16); };
  const int r = (a[0] + b[0]) / 2, g = (a[1] + b[1]) / 2, bl = (a[2] + b[2]) / 2;
  out[0] = y(a);
  out[1] = clamp8(((-38 * r - 74 * g + 112 * bl + 128) >> 8) + 128);
  out[2] = y(b);
  out[3] = clamp8(((112 * r - 94 * g - 18 * bl + 128) >> 8) + 128);
}

// One /dev/videoN. Buffers are allocated at REQBUFS (set-up); the frame path only moves
// indices through the FIFO ring and memcpy's the pre-rendered image, so it never allocates
// and D435Source's no-allocation test measures the source, not the fake.
struct FakeSys::Node {
  std::string path;
  Role role = Role::Depth;
  std::uint32_t fourcc = 0;
  int width = 0, height = 0, fps = 30;
  std::uint32_t sizeImage = 0, bytesPerLine = 0;
  std::vector<std::vector<unsigned char>> buffers;
  bool queued[kMaxBuffers] = {};
  int fifo[kMaxBuffers] = {};
  int head = 0, count = 0;
  bool streaming = false;
  std::int64_t t0 = 0;
  std::int64_t frameIndex = 0;
  int delivered = 0;
  std::vector<unsigned char> image;
  unsigned char xuReply[kHwmBufferSize] = {};
};

// An open descriptor: a device node (with the plug generation it was opened in, so a
// descriptor from before an unplug stays dead after the replug, as in the kernel) or a file.
struct FakeSys::Fd {
  Node* node = nullptr;
  int generation = 0;
  std::string path;
  std::string content;
  std::size_t pos = 0;
  bool write = false;
};

FakeSys::FakeSys() = default;
FakeSys::~FakeSys() = default;

void FakeSys::addFile(const std::string& path, const std::string& content) { files_[path] = content; }
void FakeSys::addLink(const std::string& path, const std::string& target) { links_[path] = target; }
void FakeSys::addNode(const std::string& devPath, Role role) {
  auto n = std::make_unique<Node>();
  n->path = devPath;
  n->role = role;
  std::uint32_t f[4];
  if (formatsOf(role, f) > 0) {
    n->fourcc = f[role == Role::Depth ? 1 : 0];
    n->width = role == Role::Color ? 640 : 848;
    n->height = role == Role::Color ? 360 : 480;
    n->bytesPerLine = static_cast<std::uint32_t>(n->width) * 2u;
    n->sizeImage = n->bytesPerLine * static_cast<std::uint32_t>(n->height);
  }
  nodes_.push_back(std::move(n));
}
void FakeSys::setHwmReply(std::uint32_t opcode, std::uint32_t param1, std::vector<unsigned char> reply) {
  hwm_[hwmKey(opcode, param1)] = std::move(reply);
}

void FakeSys::setUsb2(bool usb2) {
  for (auto& kv : files_) {
    const std::string& p = kv.first;
    if (p.size() > 8 && p.compare(p.size() - 8, 8, "/version") == 0) kv.second = usb2 ? " 2.10\n" : " 3.20\n";
    if (p.size() > 6 && p.compare(p.size() - 6, 6, "/speed") == 0) kv.second = usb2 ? "480\n" : "5000\n";
  }
}

Status FakeSys::loadDirectory(const std::string& dir) {
  std::ifstream in(dir + "/sysfs.txt");
  if (!in) return Status::error(Errc::NotFound, "fake device: %s/sysfs.txt not found", dir.c_str());
  std::string line;
  int lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.empty() || line[0] == '#') continue;
    // Tab-separated: kind, path, value ("\n" in a file value stands for a newline).
    const auto t1 = line.find('\t');
    const auto t2 = t1 == std::string::npos ? std::string::npos : line.find('\t', t1 + 1);
    if (t2 == std::string::npos)
      return Status::error(Errc::InvalidArgument, "fake device: sysfs.txt line %d: need kind<TAB>path<TAB>value", lineNo);
    const std::string kind = line.substr(0, t1), path = line.substr(t1 + 1, t2 - t1 - 1);
    std::string value = line.substr(t2 + 1);
    for (std::size_t p; (p = value.find("\\n")) != std::string::npos;) value.replace(p, 2, "\n");
    if (kind == "file") {
      addFile(path, value);
    } else if (kind == "link") {
      addLink(path, value);
    } else if (kind == "node") {
      Role r;
      if (value == "depth") r = Role::Depth;
      else if (value == "depth-meta") r = Role::DepthMeta;
      else if (value == "ir") r = Role::Ir;
      else if (value == "ir-meta") r = Role::IrMeta;
      else if (value == "color") r = Role::Color;
      else if (value == "color-meta") r = Role::ColorMeta;
      else return Status::error(Errc::InvalidArgument, "fake device: sysfs.txt line %d: unknown role \"%s\"", lineNo, value.c_str());
      addNode(path, r);
    } else {
      return Status::error(Errc::InvalidArgument, "fake device: sysfs.txt line %d: unknown kind \"%s\"", lineNo, kind.c_str());
    }
  }
  // hwm_<opcode hex>_<param1>.bin: the full reply (opcode echo + payload).
  const char* names[] = {"hwm_10_0.bin", "hwm_15_25.bin", "hwm_15_32.bin", "hwm_7e_0.bin", "hwm_30_0.bin", "hwm_2c_9.bin"};
  for (const char* name : names) {
    std::ifstream f(dir + "/" + name, std::ios::binary);
    if (!f) return Status::error(Errc::NotFound, "fake device: %s/%s not found", dir.c_str(), name);
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    unsigned op = 0, p1 = 0;
    if (std::sscanf(name, "hwm_%x_%u.bin", &op, &p1) != 2) continue;
    setHwmReply(op, p1, std::move(bytes));
  }
  return Status::ok();
}

int FakeSys::openDeviceFds() const {
  int n = 0;
  for (const auto& kv : fds_) n += kv.second->node != nullptr ? 1 : 0;
  return n;
}

// Symlinks are resolved by longest matching prefix, repeatedly (bounded), which is enough
// for the sysfs shapes used: /sys/class/video4linux/videoN -> /sys/devices/.../videoN and
// .../videoN/device -> the USB interface directory.
std::string FakeSys::resolve(const std::string& path) const {
  std::string p = path;
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  for (int hop = 0; hop < 16; ++hop) {
    bool changed = false;
    // Longest link that is the path or a directory prefix of it.
    std::string best;
    for (const auto& kv : links_) {
      const std::string& k = kv.first;
      if (k.size() > best.size() && p.compare(0, k.size(), k) == 0 && (p.size() == k.size() || p[k.size()] == '/'))
        best = k;
    }
    if (!best.empty()) {
      p = links_.at(best) + p.substr(best.size());
      changed = true;
    }
    if (!changed) break;
  }
  return p;
}

// While unplugged, the camera's sysfs entries and nodes vanish, as they do when uvcvideo
// unbinds after a USB disconnect.
bool FakeSys::hidden(const std::string& path) const {
  if (!unplugged_) return false;
  if (path.compare(0, 23, "/sys/class/video4linux/") == 0) return true;
  for (const auto& n : nodes_)
    if (n->path == path) return true;
  return path.find("/2-4") != std::string::npos;  // the camera's USB subtree
}

FakeSys::Node* FakeSys::nodeOf(int fd) {
  auto it = fds_.find(fd);
  return it == fds_.end() ? nullptr : it->second->node;
}

int FakeSys::open(const char* path, int flags) {
  const std::string p = resolve(path);
  if (hidden(path) || hidden(p)) return -ENOENT;
  for (auto& n : nodes_) {
    if (n->path == p) {
      if (faults.denyOpen) return -EACCES;
      auto f = std::make_unique<Fd>();
      f->node = n.get();
      f->generation = generation_;
      f->path = p;
      fds_[nextFd_] = std::move(f);
      return nextFd_++;
    }
  }
  auto it = files_.find(p);
  if (it == files_.end() && (flags & O_CREAT) == 0) return -ENOENT;
  auto f = std::make_unique<Fd>();
  f->path = p;
  if ((flags & (O_WRONLY | O_RDWR)) != 0) {
    f->write = true;
    if ((flags & O_TRUNC) != 0 || it == files_.end()) files_[p].clear();
  } else {
    f->content = it->second;
  }
  fds_[nextFd_] = std::move(f);
  return nextFd_++;
}

int FakeSys::close(int fd) {
  auto it = fds_.find(fd);
  if (it == fds_.end()) return -EBADF;
  fds_.erase(it);
  return 0;
}

ssize_t FakeSys::read(int fd, void* buf, std::size_t count) {
  auto it = fds_.find(fd);
  if (it == fds_.end()) return -EBADF;
  Fd& f = *it->second;
  if (f.node != nullptr) return -EINVAL;
  const std::size_t n = std::min(count, f.content.size() - f.pos);
  std::memcpy(buf, f.content.data() + f.pos, n);
  f.pos += n;
  return static_cast<ssize_t>(n);
}

ssize_t FakeSys::write(int fd, const void* buf, std::size_t count) {
  auto it = fds_.find(fd);
  if (it == fds_.end() || !it->second->write) return -EBADF;
  files_[it->second->path].append(static_cast<const char*>(buf), count);
  return static_cast<ssize_t>(count);
}

std::int64_t FakeSys::fileSize(const char* path) {
  auto it = files_.find(resolve(path));
  if (it == files_.end() || hidden(path)) return -ENOENT;
  return static_cast<std::int64_t>(it->second.size());
}

int FakeSys::listDir(const char* path, void (*fn)(const char* name, void* ctx), void* ctx) {
  const std::string p = resolve(path);
  std::set<std::string> names;
  auto consider = [&](const std::string& key) {
    if (key.size() > p.size() + 1 && key.compare(0, p.size(), p) == 0 && key[p.size()] == '/') {
      const std::string rest = key.substr(p.size() + 1);
      if (!hidden(p + "/" + rest)) names.insert(rest.substr(0, rest.find('/')));
    }
  };
  for (const auto& kv : files_) consider(kv.first);
  for (const auto& kv : links_) consider(kv.first);
  for (const auto& n : nodes_) consider(n->path);
  if (names.empty() && files_.count(p) == 0 && p != "/sys/class/video4linux") return -ENOENT;
  for (const auto& n : names) fn(n.c_str(), ctx);
  return 0;
}

int FakeSys::realPath(const char* path, char* buf, std::size_t size) {
  if (hidden(path)) return -ENOENT;
  const std::string p = resolve(path);
  bool exists = files_.count(p) > 0;
  for (const auto& kv : files_)
    if (!exists && kv.first.compare(0, p.size() + 1, p + "/") == 0) exists = true;
  for (const auto& n : nodes_) exists = exists || n->path == p;
  if (!exists || hidden(p)) return -ENOENT;
  if (p.size() + 1 > size) return -ENAMETOOLONG;
  std::memcpy(buf, p.c_str(), p.size() + 1);
  return static_cast<int>(p.size());
}

int FakeSys::mkdir(const char* /*path*/) { return 0; }

void FakeSys::unplug() {
  unplugged_ = true;
  sleepsWhileUnplugged_ = 0;
  ++generation_;
  for (auto& n : nodes_) {
    n->streaming = false;
    n->count = 0;
    std::fill(std::begin(n->queued), std::end(n->queued), false);
  }
}

void FakeSys::sleepUs(std::int64_t us) {
  nowUs_ += us;
  ++sleeps_;
  if (unplugged_ && faults.replugAfterSleeps >= 0 && ++sleepsWhileUnplugged_ >= faults.replugAfterSleeps) {
    // A fresh device: no buffers, default state. Old buffers stay alive (as a kernel keeps
    // a mapping valid until munmap) in the graveyard.
    unplugged_ = false;
    if (faults.replugAsUsb2) setUsb2(true);
    for (auto& n : nodes_) {
      for (auto& b : n->buffers) graveyard_.push_back(std::move(b));
      n->buffers.clear();
    }
  }
}

std::int64_t FakeSys::nextFrameUs(const Node& n) const {
  const std::int64_t period = 1000000 / (n.fps > 0 ? n.fps : 30);
  const std::int64_t offset = n.role == Role::Color ? faults.colorOffsetUs : 0;
  return n.t0 + offset + n.frameIndex * period;
}

bool FakeSys::ready(const Node& n) const {
  if (!n.streaming || n.count == 0) return false;
  if (n.role == Role::Color && faults.stallColor) return false;
  return nextFrameUs(n) <= nowUs_;
}

// Virtual time: if nothing is ready, jump to the next frame due within the time-out (or to
// the time-out itself and return 0). Tests therefore run instantly and deterministically, and
// time-outs are exact.
int FakeSys::poll(struct pollfd* fds, nfds_t nfds, int timeoutMs) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    int readyCount = 0;
    for (nfds_t i = 0; i < nfds; ++i) {
      fds[i].revents = 0;
      auto it = fds_.find(fds[i].fd);
      if (it == fds_.end()) {
        fds[i].revents = POLLNVAL;
      } else if (it->second->node == nullptr) {
        fds[i].revents = POLLIN;
      } else if (unplugged_ || it->second->generation != generation_) {
        fds[i].revents = POLLERR;  // vb2 reports an error once the device is gone
      } else if (ready(*it->second->node)) {
        fds[i].revents = POLLIN;
      }
      if (fds[i].revents != 0) ++readyCount;
    }
    if (readyCount > 0 || attempt == 1) return readyCount;
    // Nothing ready: advance virtual time to the next frame if it comes within the time-out.
    std::int64_t earliest = -1;
    for (nfds_t i = 0; i < nfds; ++i) {
      Node* n = nodeOf(fds[i].fd);
      if (n == nullptr || !n->streaming || n->count == 0 || (n->role == Role::Color && faults.stallColor)) continue;
      const std::int64_t t = nextFrameUs(*n);
      if (earliest < 0 || t < earliest) earliest = t;
    }
    const std::int64_t limit = nowUs_ + static_cast<std::int64_t>(timeoutMs) * 1000;
    if (earliest >= 0 && earliest <= limit) {
      nowUs_ = std::max(nowUs_, earliest);
    } else {
      nowUs_ = limit;
      return 0;
    }
  }
  return 0;
}

void* FakeSys::mmap(std::size_t length, int /*prot*/, int /*flags*/, int fd, off_t offset, int* err) {
  Node* n = nodeOf(fd);
  const auto index = static_cast<std::size_t>(offset / kOffsetStep);
  if (n == nullptr || index >= n->buffers.size() || length > n->buffers[index].size()) {
    if (err) *err = -EINVAL;
    return nullptr;
  }
  if (err) *err = 0;
  return n->buffers[index].data();
}

int FakeSys::munmap(void* /*addr*/, std::size_t /*length*/) { return 0; }

int FakeSys::ioctl(int fd, unsigned long request, void* arg) {
  auto it = fds_.find(fd);
  if (it == fds_.end()) return -EBADF;
  Fd& f = *it->second;
  if (f.node == nullptr) return -ENOTTY;
  if (unplugged_ || f.generation != generation_) return -ENODEV;
  return nodeIoctl(f, *f.node, request, arg);
}

// Frames are rendered from the device's own calibration (parsed from the fixture tables with
// the driver's parsers) so depth and colour agree where the brick is, as on a real camera.
void FakeSys::renderScene(Node& n) {
  // Set-up only (STREAMON): the frame bytes are rendered once, DQBUF copies them.
  const auto* t25 = hwm_.count(hwmKey(0x15, 25)) ? &hwm_.at(hwmKey(0x15, 25)) : nullptr;
  const auto* t32 = hwm_.count(hwmKey(0x15, 32)) ? &hwm_.at(hwmKey(0x15, 32)) : nullptr;
  n.image.assign(n.sizeImage, 0);
  if (t25 == nullptr || t32 == nullptr || t25->size() < 4 || t32->size() < 4) return;
  Result<CoefficientsTable> c = parseCoefficientsTable(ByteSpan(t25->data() + 4, t25->size() - 4));
  Result<RgbTable> r = parseRgbTable(ByteSpan(t32->data() + 4, t32->size() - 4));
  if (!c.isOk() || !r.isOk()) return;
  // The scene: flat ground 2.0 m below the camera (looking straight down) and one red brick,
  // 0.30 x 0.20 m top face at 1.8 m, centre (0.10, 0.05), yaw 0.3 rad (depth camera frame).
  const double cx = 0.10, cy = 0.05, yaw = 0.3, halfL = 0.15, halfW = 0.10;
  auto onBrick = [&](double x, double y) {
    const double dx = x - cx, dy = y - cy;
    const double a = dx * std::cos(yaw) + dy * std::sin(yaw), b = -dx * std::sin(yaw) + dy * std::cos(yaw);
    return std::fabs(a) <= halfL && std::fabs(b) <= halfW;
  };
  if (n.role == Role::Depth) {
    Result<Intrinsics> in = depthIntrinsics(n.width, n.height, c.value(), nullptr);
    if (!in.isOk()) return;
    sceneCalib_.depth = in.value();
    for (int v = 0; v < n.height; ++v) {
      for (int u = 0; u < n.width; ++u) {
        const double rx = (u - in->ppx) / in->fx, ry = (v - in->ppy) / in->fy;
        const bool top = onBrick(rx * kBrickTopZ, ry * kBrickTopZ) || onBrick(rx * kGroundZ, ry * kGroundZ);
        const int noise = static_cast<int>(mix(static_cast<std::uint64_t>(v) * 4099u + static_cast<std::uint64_t>(u)) % 3) - 1;
        const int mm = static_cast<int>(std::lround((top ? kBrickTopZ : kGroundZ) * 1000.0)) + noise;
        unsigned char* p = n.image.data() + static_cast<std::size_t>(v) * n.bytesPerLine + static_cast<std::size_t>(u) * 2;
        p[0] = static_cast<unsigned char>(mm & 0xFF);  // Z16 little-endian
        p[1] = static_cast<unsigned char>(mm >> 8);
      }
    }
  } else if (n.role == Role::Color) {
    Result<Intrinsics> in = colorIntrinsics(n.width, n.height, r.value());
    if (!in.isOk()) return;
    sceneCalib_.color = in.value();
    sceneCalib_.depthToColor = depthToColorExtrinsics(r.value());
    const Extrinsics toDepth = invert(sceneCalib_.depthToColor);
    for (int v = 0; v < n.height; ++v) {
      unsigned char* row = n.image.data() + static_cast<std::size_t>(v) * n.bytesPerLine;
      for (int u = 0; u < n.width; u += 2) {
        unsigned char px[2][3];
        for (int k = 0; k < 2; ++k) {
          const double rx = (u + k - in->ppx) / in->fx, ry = (v - in->ppy) / in->fy;
          const Eigen::Vector3f pc(static_cast<float>(rx * kBrickTopZ), static_cast<float>(ry * kBrickTopZ),
                                   static_cast<float>(kBrickTopZ));
          const Eigen::Vector3f pd = transformPoint(toDepth, pc);
          const int tex = static_cast<int>(mix(static_cast<std::uint64_t>(v) * 7919u + static_cast<std::uint64_t>(u + k)) % 17) - 8;
          if (onBrick(static_cast<double>(pd.x()), static_cast<double>(pd.y()))) {
            px[k][0] = 190;
            px[k][1] = 32;
            px[k][2] = 28;
          } else {
            px[k][0] = clamp8(150 + tex);
            px[k][1] = clamp8(132 + tex);
            px[k][2] = clamp8(96 + tex);
          }
        }
        rgbPairToYuyv(px[0], px[1], row + static_cast<std::size_t>(u) * 2);
      }
    }
  }
}

// The ioctl answers follow uvcvideo's behaviour as far as D435.md describes it: device_caps
// per node, unknown-GUID formats as pixelformat 0, S_FMT/S_PARM that substitute a supported
// mode instead of failing, REQBUFS that may grant fewer, XU size checked against 1024.
int FakeSys::nodeIoctl(Fd& /*f*/, Node& n, unsigned long request, void* arg) {
  const bool usb2 = [&] {
    for (const auto& kv : files_)
      if (kv.first.size() > 8 && kv.first.compare(kv.first.size() - 8, 8, "/version") == 0 &&
          kv.first.find("/2-4") != std::string::npos)
        return kv.second.find("2.") != std::string::npos;
    return false;
  }();
  Span<const Size> sizes;
  if (n.role == Role::Depth || n.role == Role::Ir) sizes = usb2 ? span(kDepthUsb2) : span(kDepthUsb3);
  if (n.role == Role::Color) sizes = usb2 ? span(kColorUsb2) : span(kColorUsb3);
  std::uint32_t formats[4];
  const int nFormats = formatsOf(n.role, formats);
  auto offers = [&](std::uint32_t fc) {
    for (int i = 0; i < nFormats; ++i)
      if (formats[i] == fc && fc != 0) return true;
    return false;
  };

  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* cap = static_cast<v4l2_capability*>(arg);
      std::memset(cap, 0, sizeof *cap);
      std::snprintf(reinterpret_cast<char*>(cap->driver), sizeof cap->driver, "uvcvideo");
      std::snprintf(reinterpret_cast<char*>(cap->card), sizeof cap->card, "Intel(R) RealSense(TM) Depth Ca");
      std::snprintf(reinterpret_cast<char*>(cap->bus_info), sizeof cap->bus_info, "usb-0000:00:14.0-4");
      cap->device_caps = (isMeta(n.role) ? V4L2_CAP_META_CAPTURE : V4L2_CAP_VIDEO_CAPTURE) | V4L2_CAP_STREAMING;
      cap->capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_META_CAPTURE | V4L2_CAP_STREAMING | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* d = static_cast<v4l2_fmtdesc*>(arg);
      if (d->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || d->index >= static_cast<std::uint32_t>(nFormats)) return -EINVAL;
      d->pixelformat = formats[d->index];
      std::snprintf(reinterpret_cast<char*>(d->description), sizeof d->description, "%s",
                    d->pixelformat == 0 ? "00000050-0000-0010-8000-00aa003" : "format");
      return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES: {
      auto* s = static_cast<v4l2_frmsizeenum*>(arg);
      if (!offers(s->pixel_format) || s->index >= sizes.size()) return -EINVAL;
      s->type = V4L2_FRMSIZE_TYPE_DISCRETE;
      s->discrete.width = static_cast<std::uint32_t>(sizes[s->index].w);
      s->discrete.height = static_cast<std::uint32_t>(sizes[s->index].h);
      return 0;
    }
    case VIDIOC_ENUM_FRAMEINTERVALS: {
      auto* iv = static_cast<v4l2_frmivalenum*>(arg);
      if (!offers(iv->pixel_format)) return -EINVAL;
      for (const Size& s : sizes) {
        if (static_cast<std::uint32_t>(s.w) != iv->width || static_cast<std::uint32_t>(s.h) != iv->height) continue;
        if (iv->index >= 6 || s.fps[iv->index] == 0) return -EINVAL;
        iv->type = V4L2_FRMIVAL_TYPE_DISCRETE;
        iv->discrete.numerator = 1;
        iv->discrete.denominator = static_cast<std::uint32_t>(s.fps[iv->index]);
        return 0;
      }
      return -EINVAL;
    }
    case VIDIOC_S_FMT: {
      auto* fmt = static_cast<v4l2_format*>(arg);
      if (fmt->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || nFormats == 0) return -EINVAL;
      if (n.streaming || !n.buffers.empty()) return -EBUSY;
      // Like uvcvideo: an unknown format or size is replaced by one the device has.
      std::uint32_t fc = fmt->fmt.pix.pixelformat;
      if (!offers(fc)) fc = formats[n.role == Role::Depth ? 1 : 0];
      const Size* pick = &sizes[0];
      for (const Size& s : sizes)
        if (static_cast<std::uint32_t>(s.w) == fmt->fmt.pix.width && static_cast<std::uint32_t>(s.h) == fmt->fmt.pix.height)
          pick = &s;
      n.fourcc = fc;
      n.width = pick->w;
      n.height = pick->h;
      n.bytesPerLine = static_cast<std::uint32_t>(n.width) * 2u;  // Z16, YUYV, Y8I: 2 bytes a pixel
      n.sizeImage = n.bytesPerLine * static_cast<std::uint32_t>(n.height);
      fmt->fmt.pix.pixelformat = n.fourcc;
      fmt->fmt.pix.width = static_cast<std::uint32_t>(n.width);
      fmt->fmt.pix.height = static_cast<std::uint32_t>(n.height);
      fmt->fmt.pix.bytesperline = n.bytesPerLine;
      fmt->fmt.pix.sizeimage = n.sizeImage;
      return 0;
    }
    case VIDIOC_S_PARM: {
      auto* p = static_cast<v4l2_streamparm*>(arg);
      const auto& tpf = p->parm.capture.timeperframe;
      const int want = tpf.numerator == 0 ? 30 : static_cast<int>(tpf.denominator / tpf.numerator);
      int chosen = 0;
      for (const Size& s : sizes) {
        if (s.w != n.width || s.h != n.height) continue;
        chosen = s.fps[0];
        for (int i = 0; i < 6 && s.fps[i] != 0; ++i)
          if (s.fps[i] == want) chosen = want;
      }
      if (chosen == 0) return -EINVAL;
      n.fps = chosen;
      p->parm.capture.timeperframe.numerator = 1;
      p->parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(chosen);
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* rb = static_cast<v4l2_requestbuffers*>(arg);
      if (rb->memory != V4L2_MEMORY_MMAP) return -EINVAL;
      if (n.streaming) return -EBUSY;
      n.buffers.clear();
      n.count = 0;
      n.head = 0;
      std::fill(std::begin(n.queued), std::end(n.queued), false);
      if (rb->count == 0) return 0;
      std::uint32_t grant = std::min<std::uint32_t>(rb->count, kMaxBuffers);
      if (faults.grantBuffers >= 0) grant = std::min<std::uint32_t>(grant, static_cast<std::uint32_t>(faults.grantBuffers));
      n.buffers.assign(grant, std::vector<unsigned char>(n.sizeImage));
      rb->count = grant;
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= n.buffers.size()) return -EINVAL;
      b->length = static_cast<std::uint32_t>(n.buffers[b->index].size());
      b->m.offset = static_cast<std::uint32_t>(b->index * static_cast<std::uint32_t>(kOffsetStep));
      return 0;
    }
    case VIDIOC_QBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= n.buffers.size() || n.queued[b->index]) return -EINVAL;
      n.queued[b->index] = true;
      n.fifo[(n.head + n.count) % kMaxBuffers] = static_cast<int>(b->index);
      ++n.count;
      return 0;
    }
    case VIDIOC_DQBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (!n.streaming) return -EINVAL;
      if (n.role == Role::Depth && faults.unplugAfterDepthFrames >= 0 && n.delivered >= faults.unplugAfterDepthFrames) {
        faults.unplugAfterDepthFrames = -1;
        unplug();
        return -ENODEV;
      }
      ++dqbufCount_;
      if (faults.spuriousEagainEvery > 0 && dqbufCount_ % faults.spuriousEagainEvery == 0) return -EAGAIN;
      if (n.role == Role::Color && faults.skipColorEvery > 0 && (n.frameIndex + 1) % faults.skipColorEvery == 0 &&
          ready(n))
        ++n.frameIndex;  // this frame was lost on the wire
      if (!ready(n)) return -EAGAIN;
      const int idx = n.fifo[n.head];
      n.head = (n.head + 1) % kMaxBuffers;
      --n.count;
      n.queued[idx] = false;
      std::vector<unsigned char>& buf = n.buffers[static_cast<std::size_t>(idx)];
      std::memcpy(buf.data(), n.image.data(), std::min(buf.size(), n.image.size()));
      ++n.delivered;
      const std::int64_t ts = nextFrameUs(n);
      std::memset(b, 0, sizeof *b);
      b->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      b->memory = V4L2_MEMORY_MMAP;
      b->index = static_cast<std::uint32_t>(idx);
      b->bytesused = n.sizeImage;
      b->flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
      b->sequence = static_cast<std::uint32_t>(n.frameIndex);
      b->timestamp.tv_sec = ts / 1000000;
      b->timestamp.tv_usec = ts % 1000000;
      b->length = static_cast<std::uint32_t>(buf.size());
      if (n.role == Role::Depth && faults.shortDepthEvery > 0 && n.delivered % faults.shortDepthEvery == 0)
        b->bytesused = n.sizeImage / 2;
      if (n.role == Role::Color && faults.errorColorEvery > 0 && n.delivered % faults.errorColorEvery == 0)
        b->flags |= V4L2_BUF_FLAG_ERROR;
      ++n.frameIndex;
      return 0;
    }
    case VIDIOC_STREAMON: {
      if (n.buffers.empty()) return -EINVAL;
      if (!n.streaming) {
        renderScene(n);
        n.streaming = true;
        n.t0 = nowUs_;
        n.frameIndex = 0;
      }
      return 0;
    }
    case VIDIOC_STREAMOFF: {
      n.streaming = false;
      n.count = 0;
      n.head = 0;
      std::fill(std::begin(n.queued), std::end(n.queued), false);
      return 0;
    }
    case UVCIOC_CTRL_QUERY: {
      auto* q = static_cast<uvc_xu_control_query*>(arg);
      // Only the depth node's VideoControl chain holds unit 3 (D435.md 4.1).
      if (n.role != Role::Depth || q->unit != kDepthXuUnit || q->selector != kDepthXuHwmSelector) return -ENOENT;
      if (q->size != kHwmBufferSize) return -ENOBUFS;  // uvcvideo checks against GET_LEN
      if (faults.xuIoError) return -EIO;
      if (q->query == UVC_SET_CUR) {
        const unsigned char* req = q->data;
        std::memset(n.xuReply, 0, sizeof n.xuReply);
        const std::uint32_t op = getU32(req + 4), p1 = getU32(req + 8);
        const bool framed = req[2] == 0xAB && req[3] == 0xCD;
        auto it = hwm_.find(hwmKey(op, p1));
        if (it == hwm_.end() && op != 0x15 && op != 0x2C) it = hwm_.find(hwmKey(op, 0));
        if (framed && op == static_cast<std::uint32_t>(HwmOpcode::RecParamsGet) && faults.noRecParams) it = hwm_.end();
        if (!framed || it == hwm_.end() || it->second.size() < 4) {
          // Error reply: the echo is a negative code, no payload.
          putU32(n.xuReply, static_cast<std::uint32_t>(op == 0x15 && framed ? -28 : -1));
          putU32(n.xuReply + kHwmSizeOffset, 0);
        } else {
          std::memcpy(n.xuReply, it->second.data(), std::min(it->second.size(), kHwmSizeOffset));
          if (faults.corruptRgbTable && op == 0x15 && p1 == 32) n.xuReply[4 + 100] ^= 0x5A;
          putU32(n.xuReply + kHwmSizeOffset, static_cast<std::uint32_t>(it->second.size() - 4));
        }
        return 0;
      }
      if (q->query == UVC_GET_CUR) {
        std::memcpy(q->data, n.xuReply, kHwmBufferSize);
        return 0;
      }
      return -EINVAL;
    }
    default: return -ENOTTY;
  }
}

// ---- The constructed fixture --------------------------------------------------------------

namespace {

std::vector<unsigned char> reply(std::uint32_t op, const unsigned char* payload, std::size_t n) {
  std::vector<unsigned char> r(4 + n);
  putU32(r.data(), op);
  if (n) std::memcpy(r.data() + 4, payload, n);
  return r;
}

Status writeBytes(const std::string& path, const std::vector<unsigned char>& b) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  if (!f) return Status::error(Errc::Io, "cannot write %s", path.c_str());
  return Status::ok();
}

}  // namespace

// The fixture generator. Values come from D435.md sec. 6 (one real D435i unit as captured in
// librealsense's unit tests) and layouts from sec. 4; serials are invented.
Status writeD435Fixture(const std::string& dir) {
  // Step 1: sysfs. One D435 at USB port 2-4 (SuperSpeed), six nodes as uvcvideo makes them
  // (video + metadata per streaming interface, D435.md 2.1), plus a non-Intel webcam.
  const std::string usb = "/sys/devices/pci0000:00/0000:00:14.0/usb2/2-4";
  std::ostringstream s;
  s << "# Constructed from D435.md (not a capture). kind<TAB>path<TAB>value; \\n = newline.\n";
  s << "file\t" << usb << "/version\t 3.20\\n\n";
  s << "file\t" << usb << "/speed\t5000\\n\n";
  s << "file\t" << usb << "/busnum\t2\\n\n";
  s << "file\t" << usb << "/devnum\t5\\n\n";
  s << "file\t" << usb << "/devpath\t4\\n\n";
  s << "file\t" << usb << "/idVendor\t8086\\n\n";
  s << "file\t" << usb << "/idProduct\t0b07\\n\n";
  s << "file\t" << usb << "/serial\tFAKE00D43501\\n\n";
  s << "file\t" << usb << "/product\tIntel(R) RealSense(TM) Depth Camera 435\\n\n";
  struct N {
    int num;
    const char* iface;
    const char* mi;
    const char* role;
  };
  const N nodes[] = {{0, "2-4:1.0", "00", "depth"}, {1, "2-4:1.0", "00", "depth-meta"}, {2, "2-4:1.0", "00", "ir"},
                     {3, "2-4:1.0", "00", "ir-meta"}, {4, "2-4:1.3", "03", "color"},     {5, "2-4:1.3", "03", "color-meta"}};
  for (const char* iface : {"2-4:1.0", "2-4:1.3"}) {
    const bool rgb = std::strcmp(iface, "2-4:1.3") == 0;
    s << "file\t" << usb << "/" << iface << "/bInterfaceNumber\t" << (rgb ? "03" : "00") << "\\n\n";
    s << "file\t" << usb << "/" << iface << "/bInterfaceClass\t0e\\n\n";
    s << "file\t" << usb << "/" << iface << "/modalias\tusb:v8086p0B07d5013dcEFdsc02dp01ic0Eisc01ip00in"
      << (rgb ? "03" : "00") << "\\n\n";
  }
  for (const N& n : nodes) {
    const std::string vdir = usb + "/" + n.iface + "/video4linux/video" + std::to_string(n.num);
    s << "link\t/sys/class/video4linux/video" << n.num << "\t" << vdir << "\n";
    s << "link\t" << vdir << "/device\t" << usb << "/" << n.iface << "\n";
    s << "file\t" << vdir << "/name\tIntel(R) RealSense(TM) Depth Ca\\n\n";
    s << "file\t" << vdir << "/dev\t81:" << n.num << "\\n\n";
    s << "node\t/dev/video" << n.num << "\t" << n.role << "\n";
  }
  const std::string cam = "/sys/devices/pci0000:00/0000:00:14.0/usb1/1-2";
  s << "file\t" << cam << "/version\t 2.00\\n\n";
  s << "file\t" << cam << "/1-2:1.0/bInterfaceNumber\t00\\n\n";
  s << "file\t" << cam << "/1-2:1.0/modalias\tusb:v046Dp085Bd0016dcEFdsc02dp01ic0Eisc01ip00in00\\n\n";
  s << "link\t/sys/class/video4linux/video6\t" << cam << "/1-2:1.0/video4linux/video6\n";
  s << "link\t" << cam << "/1-2:1.0/video4linux/video6/device\t" << cam << "/1-2:1.0\n";
  s << "file\t" << cam << "/1-2:1.0/video4linux/video6/name\tC925e\\n\n";
  {
    std::ofstream f(dir + "/sysfs.txt", std::ios::trunc);
    f << s.str();
    if (!f) return Status::error(Errc::Io, "cannot write %s/sysfs.txt", dir.c_str());
  }

  // Step 2: GVD. FW 5.13.0.50 (bytes 12..15 reversed), optic serial at 48, global-shutter
  // depth (166 = 2), RGB present (174), no IMU (178) — offsets D435.md 4.2.
  std::vector<unsigned char> gvd(256, 0);
  gvd[12] = 50;
  gvd[13] = 0;
  gvd[14] = 13;
  gvd[15] = 5;
  const unsigned char serial[6] = {0xFA, 0x4E, 0x00, 0xD4, 0x35, 0x01};
  std::memcpy(gvd.data() + 48, serial, 6);
  std::memcpy(gvd.data() + 64, serial, 6);
  gvd[166] = 2;
  gvd[174] = 1;
  CUBOID_TRY(writeBytes(dir + "/hwm_10_0.bin", reply(0x10, gvd.data(), gvd.size())));

  // Step 3: coefficients table 25 with the typical rect_params of D435.md 6 (1280x720,
  // 848x480 = 1280x720 x 0.6625, 640x480 crop, 640x360, 424x240); the rest scaled from 1280x720.
  CoefficientsTable t25;
  t25.header.versionMajor = 3;
  t25.header.versionMinor = 0;
  t25.baselineMm = -49.864f;
  t25.distortionModel = 1;
  for (int i = 0; i < 16; ++i) {
    // Resolutions without a typical value: the 1920x1080 entry scaled (the rule of D435.md 4.5).
    const RectResolution r = kRectResolutions[i];
    if (r.width == 0) continue;
    const float sx = static_cast<float>(r.width) / 1920.0f, sy = static_cast<float>(r.height) / 1080.0f;
    t25.rect[i] = RectParams{947.01f * sx, 947.01f * sy, 960.36f * sx, 536.01f * sy};
  }
  t25.rect[1] = RectParams{631.34f, 631.34f, 640.24f, 357.34f};
  t25.rect[3] = RectParams{418.26f, 418.26f, 424.16f, 238.24f};
  t25.rect[2] = RectParams{378.81f, 378.81f, 320.14f, 238.41f};
  t25.rect[4] = RectParams{315.67f, 315.67f, 320.12f, 178.67f};
  t25.rect[5] = RectParams{209.13f, 209.13f, 212.08f, 119.08f};
  t25.rect[0] = RectParams{947.01f, 947.01f, 960.36f, 536.01f};
  std::vector<unsigned char> b25(512);
  encodeCoefficientsTable(t25, MutableByteSpan(b25.data(), b25.size()));
  CUBOID_TRY(writeBytes(dir + "/hwm_15_25.bin", reply(0x15, b25.data(), b25.size())));

  // Step 4: RGB table 32: normalized intrinsics of the 1280x720 reference (fx 908.09, fy 908.42,
  // ppx 646.97, ppy 361.90), calibration 1920x1080, zero distortion, R a 3 mrad rotation,
  // translation_rect (15.08, 0.005, 0.17) mm (so depth->colour t ~ +15 mm, D435.md 6).
  RgbTable t32;
  t32.header.versionMajor = 3;
  t32.header.versionMinor = 0;
  t32.intrinsicN[0] = static_cast<float>(908.09 / 640.0);
  t32.intrinsicN[2] = static_cast<float>(646.97 / 640.0 - 1.0);
  t32.intrinsicN[4] = static_cast<float>(908.42 / 360.0);
  t32.intrinsicN[5] = static_cast<float>(361.90 / 360.0 - 1.0);
  t32.intrinsicN[8] = 1.0f;
  t32.calibWidth = 1920;
  t32.calibHeight = 1080;
  {
    // Rotation about the axis (0.3, 1, 0.1)/|.| by 3.1 mrad (Rodrigues), stored column-major.
    const double ax[3] = {0.3, 1.0, 0.1};
    const double len = std::sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
    const double k[3] = {ax[0] / len, ax[1] / len, ax[2] / len}, th = 0.0031;
    const double c = std::cos(th), sn = std::sin(th), v = 1 - c;
    const double R[3][3] = {{c + k[0] * k[0] * v, k[0] * k[1] * v - k[2] * sn, k[0] * k[2] * v + k[1] * sn},
                            {k[1] * k[0] * v + k[2] * sn, c + k[1] * k[1] * v, k[1] * k[2] * v - k[0] * sn},
                            {k[2] * k[0] * v - k[1] * sn, k[2] * k[1] * v + k[0] * sn, c + k[2] * k[2] * v}};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) t32.rotationRect[j * 3 + i] = static_cast<float>(R[i][j]);
  }
  t32.translationRectMm[0] = 15.08f;
  t32.translationRectMm[1] = 0.005f;
  t32.translationRectMm[2] = 0.17f;
  std::vector<unsigned char> b32(256);
  encodeRgbTable(t32, MutableByteSpan(b32.data(), b32.size()));
  CUBOID_TRY(writeBytes(dir + "/hwm_15_32.bin", reply(0x15, b32.data(), b32.size())));

  // Step 5: RECPARAMSGET: the same rectified values as records (FW >= 5.11.9.5 answers it).
  RecParamsList rec;
  const int order[] = {1, 3, 2, 4, 5, 7, 0};
  for (int i : order) {
    auto& it = rec.items[rec.count++];
    it.width = kRectResolutions[i].width;
    it.height = kRectResolutions[i].height;
    it.p = t25.rect[i];
  }
  std::vector<unsigned char> brec(static_cast<std::size_t>(rec.count) * 20);
  encodeRecParams(rec, MutableByteSpan(brec.data(), brec.size()));
  CUBOID_TRY(writeBytes(dir + "/hwm_7e_0.bin", reply(0x7E, brec.data(), brec.size())));

  // Step 6: UAMG = advanced mode on; GET_ADV depth table: 1000 um units, clamps 0..65535,
  // disparity multiplier 32, shift 0 (D435.md 3).
  const unsigned char on[4] = {1, 0, 0, 0};
  CUBOID_TRY(writeBytes(dir + "/hwm_30_0.bin", reply(0x30, on, sizeof on)));
  unsigned char dt[20];
  putU32(dt, 1000);
  putU32(dt + 4, 0);
  putU32(dt + 8, 65535);
  putU32(dt + 12, 32);
  putU32(dt + 16, 0);
  return writeBytes(dir + "/hwm_2c_9.bin", reply(0x2C, dt, sizeof dt));
}

}  // namespace cuboid::fake
