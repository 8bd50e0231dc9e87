// SPDX-License-Identifier: MIT
// D435 discovery: finds the depth (Z16) and colour (YUYV) nodes of each attached camera.
#pragma once

#include <cstdint>

#include "cuboid/status.h"
#include "platform/sys.h"

namespace cuboid {

constexpr std::uint16_t kIntelVid = 0x8086;    ///< D435.md sec. 1
constexpr std::uint16_t kD435Pid = 0x0B07;     ///< D435
constexpr std::uint16_t kD435iPid = 0x0B3A;    ///< D435i (same imagers)

/// One camera: the nodes of one USB device, grouped by its sysfs path.
struct D435Camera {
  char usbPath[200] = {};     ///< sysfs directory of the USB device (resolved), the group key
  std::uint16_t vid = 0, pid = 0;
  char usbVersion[8] = {};    ///< sysfs `version`, trimmed ("3.20", "2.10"); "" when absent
  int speedMbps = 0;          ///< sysfs `speed` (5000 = SuperSpeed, 480 = high speed); 0 unknown
  bool usb3 = false;          ///< link is USB 3.x (version major >= 3, or speed >= 5000)
  char serial[32] = {};       ///< sysfs `serial` (USB string), "" when absent
  char depthNode[48] = {};    ///< /dev/videoN offering Z16 on interface 0; "" when not found
  char colorNode[48] = {};    ///< /dev/videoN offering YUYV on interface 3; "" when not found
  char card[33] = {};         ///< V4L2 card name of the depth node
  int videoNodes = 0;         ///< every video4linux node of this camera (incl. IR, metadata)
  int irNodes = 0;            ///< interface-0 capture nodes without Z16 (IR), skipped
  int metaNodes = 0;          ///< metadata nodes (V4L2_CAP_META_CAPTURE), skipped
  char problem[160] = {};     ///< first problem seen (e.g. "open /dev/video2: EACCES"), "" if none
  int nodeNumbers[12] = {};   ///< the N of each /dev/videoN, ascending
  int nodeCount = 0;

  bool complete() const { return depthNode[0] != '\0' && colorNode[0] != '\0'; }
};

/// Where discovery looks; tests point these at a fake tree served by a fake Sys.
struct DiscoveryRoots {
  const char* sys = "/sys";  ///< sysfs mount
  const char* dev = "/dev";  ///< device nodes
};

/// The cameras found, in the order of their lowest video node number.
struct D435List {
  static constexpr int kMaxCameras = 4;
  D435Camera cameras[kMaxCameras];
  int count = 0;
  int ignoredCameras = 0;  ///< D435s beyond kMaxCameras
};

/// Step by step (D435.md 2.2): list sysfs video4linux, sort numerically, read each node's
/// USB modalias (VID 8086, PID 0B07/0B3A) and bInterfaceNumber (0 = stereo, 3 = colour),
/// group by USB device path, read the link's `version`/`speed`, then QUERYCAP (metadata
/// nodes skipped) and ENUM_FMT (Z16 = depth; other interface-0 nodes are IR). No camera
/// is not an error: `out.count` is 0. Errors only when sysfs itself cannot be listed.
Status discoverD435(Sys& sys, D435List& out, const DiscoveryRoots& roots = DiscoveryRoots{});

/// Picks a camera: "auto" (or "" / null) = the first complete one; otherwise `sel` is a
/// /dev/videoN path of any of the camera's nodes, its USB sysfs path or its serial.
/// NotFound names what was looked for and what exists.
Result<int> selectCamera(const D435List& list, const char* sel);

}  // namespace cuboid
