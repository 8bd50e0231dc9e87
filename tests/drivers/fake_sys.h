// SPDX-License-Identifier: MIT
// FakeSys: a Sys that answers like a D435 under uvcvideo (sysfs, V4L2, XU HWM), with faults.
// Test hook: also linked into the app for `cuboid info|record --fake-device DIR`.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cuboid/camera.h"
#include "cuboid/status.h"
#include "platform/sys.h"

namespace cuboid::fake {

/// Faults to inject; all off by default. Counters count delivered frames of that stream.
struct Faults {
  int unplugAfterDepthFrames = -1;  ///< after this many depth frames the device vanishes (ENODEV)
  int replugAfterSleeps = -1;       ///< while unplugged, come back after this many sleepUs calls (-1 never)
  bool replugAsUsb2 = false;        ///< come back on a USB 2 link
  int spuriousEagainEvery = 0;      ///< every Nth DQBUF answers EAGAIN although poll said ready
  int shortDepthEvery = 0;          ///< every Nth depth buffer has bytesused = half a frame
  int errorColorEvery = 0;          ///< every Nth colour buffer is flagged V4L2_BUF_FLAG_ERROR
  int skipColorEvery = 0;           ///< every Nth colour frame is lost on the wire (unpaired depth)
  int grantBuffers = -1;            ///< REQBUFS grants at most this many (-1 = as asked, max 16)
  bool stallColor = false;          ///< the colour stream never delivers (time-outs)
  bool xuIoError = false;           ///< UVCIOC_CTRL_QUERY fails with EIO
  bool noRecParams = false;         ///< RECPARAMSGET answers WRONG_COMMAND (old firmware)
  bool corruptRgbTable = false;     ///< flip one byte of table 32 (CRC mismatch)
  bool denyOpen = false;            ///< opening a /dev/video node gives EACCES
  std::int64_t colorOffsetUs = 3000;  ///< colour exposure lags depth by this much
};

enum class Role { Depth, DepthMeta, Ir, IrMeta, Color, ColorMeta };

/// A fake machine with one D435. Everything is in memory; time is virtual (poll and sleepUs
/// advance it, nothing really waits). The frame path (poll/DQBUF/QBUF) does not allocate.
class FakeSys final : public Sys {
public:
  FakeSys();
  ~FakeSys() override;

  /// Loads a device description written by writeD435Fixture(): sysfs.txt (file/link/node
  /// lines) and hwm_*.bin replies. Reads through the real file system.
  Status loadDirectory(const std::string& dir);
  /// Switches the sysfs link speed: version " 2.10", speed 480 (true) or " 3.20", 5000.
  void setUsb2(bool usb2);

  Faults faults;

  // Building blocks (loadDirectory uses them; tests can add more).
  void addFile(const std::string& path, const std::string& content);
  void addLink(const std::string& path, const std::string& target);
  void addNode(const std::string& devPath, Role role);
  void setHwmReply(std::uint32_t opcode, std::uint32_t param1, std::vector<unsigned char> reply);

  // Observations for tests.
  std::int64_t nowUs() const { return nowUs_; }
  int openDeviceFds() const;
  int sleeps() const { return sleeps_; }
  bool unplugged() const { return unplugged_; }
  /// The scene the frames show (depth camera frame): for tests that check pixel content.
  static constexpr double kGroundZ = 2.0, kBrickTopZ = 1.8;
  const CameraCalibration& sceneCalibration() const { return sceneCalib_; }

  // Sys
  int open(const char* path, int flags) override;
  int close(int fd) override;
  ssize_t read(int fd, void* buf, std::size_t count) override;
  ssize_t write(int fd, const void* buf, std::size_t count) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  void* mmap(std::size_t length, int prot, int flags, int fd, off_t offset, int* err) override;
  int munmap(void* addr, std::size_t length) override;
  int poll(struct pollfd* fds, nfds_t nfds, int timeoutMs) override;
  std::int64_t fileSize(const char* path) override;
  int listDir(const char* path, void (*fn)(const char* name, void* ctx), void* ctx) override;
  int realPath(const char* path, char* buf, std::size_t size) override;
  int mkdir(const char* path) override;
  std::int64_t monotonicUs() override { return nowUs_; }
  void sleepUs(std::int64_t us) override;

  struct Node;
  struct Fd;

private:
  std::string resolve(const std::string& path) const;
  bool hidden(const std::string& path) const;
  Node* nodeOf(int fd);
  int nodeIoctl(Fd& f, Node& n, unsigned long request, void* arg);
  bool ready(const Node& n) const;
  std::int64_t nextFrameUs(const Node& n) const;
  void unplug();
  void renderScene(Node& n);

  std::map<std::string, std::string> files_;
  std::map<std::string, std::string> links_;
  std::vector<std::unique_ptr<Node>> nodes_;
  std::map<int, std::unique_ptr<Fd>> fds_;
  std::map<std::uint64_t, std::vector<unsigned char>> hwm_;
  CameraCalibration sceneCalib_;
  int nextFd_ = 100;
  std::int64_t nowUs_ = 1000000;
  int sleeps_ = 0;
  bool unplugged_ = false;
  int sleepsWhileUnplugged_ = 0;
  int generation_ = 0;
  int dqbufCount_ = 0;
  std::vector<std::vector<unsigned char>> graveyard_;
};

/// Writes the constructed D435 description (see fixtures/devices/README.md) into `dir`.
/// Tables are built from D435.md sec. 4 layouts and sec. 6 typical values, with valid CRCs.
Status writeD435Fixture(const std::string& dir);

/// YUYV encoder (BT.601 studio swing, inverse of the decoder the colour stage uses) for
/// building frames: 2 pixels -> Y0 U Y1 V with U, V from the pair's average.
void rgbPairToYuyv(const unsigned char rgb0[3], const unsigned char rgb1[3], unsigned char out[4]);

}  // namespace cuboid::fake
