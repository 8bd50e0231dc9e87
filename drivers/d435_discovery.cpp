// SPDX-License-Identifier: MIT
// D435 discovery over sysfs + V4L2 (the same walk librealsense's Linux backend does, D435.md 2.2).
#include "drivers/d435_discovery.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "drivers/v4l2_device.h"

namespace cuboid {
namespace {

// Upper bound on /dev/videoN entries examined; a machine with more than 64 V4L2 nodes has
// far more cameras than this code supports (kMaxCameras).
constexpr int kMaxNodes = 64;

struct NodeList {
  int numbers[kMaxNodes];
  int count = 0;
};

// sysfs attributes end in '\n' and `version` has a leading space (" 3.20", D435.md 1), so
// values are trimmed on both sides before use.
// Reads a small sysfs attribute into buf, trimmed of surrounding whitespace. False if absent.
bool readAttr(Sys& sys, const char* path, char* buf, std::size_t size) {
  const std::int64_t n = readWholeFile(sys, path, buf, size - 1);
  if (n < 0) return false;
  buf[n] = '\0';
  std::size_t end = static_cast<std::size_t>(n);
  while (end > 0 && (buf[end - 1] == '\n' || buf[end - 1] == ' ' || buf[end - 1] == '\t')) buf[--end] = '\0';
  std::size_t start = 0;
  while (buf[start] == ' ' || buf[start] == '\t') ++start;
  if (start > 0) std::memmove(buf, buf + start, end - start + 1);
  return true;
}

// The USB interface's modalias carries the device's VID/PID (D435.md 2.2 step 2); reading it
// from the interface avoids walking up to the device directory for every node.
// "usb:v8086p0B07d5013dc..." -> vid, pid.
bool parseModalias(const char* s, std::uint16_t* vid, std::uint16_t* pid) {
  if (std::strncmp(s, "usb:v", 5) != 0 || std::strlen(s) < 14 || s[9] != 'p') return false;
  char hex[5] = {};
  std::memcpy(hex, s + 5, 4);
  char* end = nullptr;
  const unsigned long v = std::strtoul(hex, &end, 16);
  if (*end != '\0') return false;
  std::memcpy(hex, s + 10, 4);
  const unsigned long p = std::strtoul(hex, &end, 16);
  if (*end != '\0') return false;
  *vid = static_cast<std::uint16_t>(v);
  *pid = static_cast<std::uint16_t>(p);
  return true;
}

// Bounded copy that always terminates (cuts long input).
template <std::size_t N>
void copyStr(char (&dst)[N], const char* src) {
  std::size_t n = 0;
  while (n + 1 < N && src[n] != '\0') {
    dst[n] = src[n];
    ++n;
  }
  dst[n] = '\0';
}

void setProblem(D435Camera& cam, const char* msg) {
  if (cam.problem[0] == '\0') copyStr(cam.problem, msg);
}

}  // namespace

Status discoverD435(Sys& sys, D435List& out, const DiscoveryRoots& roots) {
  out = D435List{};
  // Step 1: list /sys/class/video4linux and keep the videoN entries, sorted numerically so
  // video2 comes before video11 (librealsense relies on this order to pair metadata nodes).
  char dir[256];
  std::snprintf(dir, sizeof dir, "%s/class/video4linux", roots.sys);
  NodeList nodes;
  const int lr = sys.listDir(
      dir,
      [](const char* name, void* ctx) {
        auto* list = static_cast<NodeList*>(ctx);
        if (std::strncmp(name, "video", 5) != 0 || name[5] == '\0' || list->count == kMaxNodes) return;
        char* end = nullptr;
        const long n = std::strtol(name + 5, &end, 10);
        if (*end != '\0' || n < 0 || n > 9999) return;
        list->numbers[list->count++] = static_cast<int>(n);
      },
      &nodes);
  if (lr == -ENOENT) return Status::ok();  // no V4L2 devices at all (no uvcvideo loaded)
  if (lr < 0) return Status::error(errcFromErrno(lr), "discovery: list %s: %s", dir, errnoName(lr));
  std::sort(nodes.numbers, nodes.numbers + nodes.count);

  // One pass over the sorted nodes. Nodes of other vendors are dropped before any open(), so
  // discovery never disturbs a webcam another process is using.
  for (int k = 0; k < nodes.count; ++k) {
    const int n = nodes.numbers[k];
    // Step 2: the node's parent is the USB interface; its modalias gives VID/PID.
    char path[320];
    char iface[256];
    std::snprintf(path, sizeof path, "%s/video%d/device", dir, n);
    if (sys.realPath(path, iface, sizeof iface) < 0) continue;  // virtual node (no device)
    char attr[128];
    std::snprintf(path, sizeof path, "%s/modalias", iface);
    std::uint16_t vid = 0, pid = 0;
    if (!readAttr(sys, path, attr, sizeof attr) || !parseModalias(attr, &vid, &pid)) continue;
    if (vid != kIntelVid || (pid != kD435Pid && pid != kD435iPid)) continue;
    std::snprintf(path, sizeof path, "%s/bInterfaceNumber", iface);
    if (!readAttr(sys, path, attr, sizeof attr)) continue;
    // bInterfaceNumber is hex in sysfs; 0 = stereo (depth + IR), 3 = RGB on the D435/D435i.
    const long mi = std::strtol(attr, nullptr, 16);

    // Step 3: group by the USB device directory (the interface's parent).
    char usb[200];
    copyStr(usb, iface);
    char* slash = std::strrchr(usb, '/');
    if (slash == nullptr) continue;
    *slash = '\0';
    D435Camera* cam = nullptr;
    for (int c = 0; c < out.count; ++c)
      if (std::strcmp(out.cameras[c].usbPath, usb) == 0) cam = &out.cameras[c];
    if (cam == nullptr) {
      if (out.count == D435List::kMaxCameras) {
        ++out.ignoredCameras;
        continue;
      }
      cam = &out.cameras[out.count++];
      copyStr(cam->usbPath, usb);
      cam->vid = vid;
      cam->pid = pid;
      // Step 4: link speed. `version` is bcdUSB (" 3.20"), `speed` is Mbit/s (D435.md 1, 7.4).
      std::snprintf(path, sizeof path, "%s/version", usb);
      if (readAttr(sys, path, attr, sizeof attr)) copyStr(cam->usbVersion, attr);
      std::snprintf(path, sizeof path, "%s/speed", usb);
      if (readAttr(sys, path, attr, sizeof attr)) cam->speedMbps = std::atoi(attr);
      std::snprintf(path, sizeof path, "%s/serial", usb);
      if (readAttr(sys, path, attr, sizeof attr)) copyStr(cam->serial, attr);
      const int major = cam->usbVersion[0] != '\0' ? std::atoi(cam->usbVersion) : 0;
      cam->usb3 = major >= 3 || (major == 0 && cam->speedMbps >= 5000);
    }
    ++cam->videoNodes;
    if (cam->nodeCount < 12) cam->nodeNumbers[cam->nodeCount++] = n;

    // Step 5: QUERYCAP tells metadata from video; ENUM_FMT tells depth (Z16) from IR.
    char node[48];
    std::snprintf(node, sizeof node, "%s/video%d", roots.dev, n);
    V4l2Device dev(sys);
    Status s = dev.open(node);
    if (!s.isOk()) {
      setProblem(*cam, s.message());
      continue;
    }
    if (dev.isMetaCapture() || !dev.isVideoCapture()) {
      ++cam->metaNodes;
      continue;
    }
    if (mi == 0) {
      Result<bool> z16 = dev.offersFormat(kFourccZ16);
      if (!z16.isOk()) {
        setProblem(*cam, z16.status().message());
      } else if (z16.value() && cam->depthNode[0] == '\0') {
        copyStr(cam->depthNode, node);
        copyStr(cam->card, dev.card());
      } else {
        ++cam->irNodes;
      }
    } else if (mi == 3) {
      Result<bool> yuyv = dev.offersFormat(kFourccYuyv);
      if (!yuyv.isOk()) {
        setProblem(*cam, yuyv.status().message());
      } else if (yuyv.value() && cam->colorNode[0] == '\0') {
        copyStr(cam->colorNode, node);
      }
    }
  }
  return Status::ok();
}

// Selection accepts what a user has at hand: the /dev path they see in `cuboid info`, the
// sysfs path (stable per USB port), or the serial (stable per camera, survives a new port).
Result<int> selectCamera(const D435List& list, const char* sel) {
  const bool automatic = sel == nullptr || *sel == '\0' || std::strcmp(sel, "auto") == 0;
  for (int c = 0; c < list.count; ++c) {
    const D435Camera& cam = list.cameras[c];
    if (automatic) {
      if (cam.complete()) return c;
      continue;
    }
    if (std::strcmp(sel, cam.usbPath) == 0 || (cam.serial[0] != '\0' && std::strcmp(sel, cam.serial) == 0) ||
        std::strcmp(sel, cam.depthNode) == 0 || std::strcmp(sel, cam.colorNode) == 0)
      return c;
    // Any /dev/videoN of the camera (IR or metadata node) selects it too.
    const char* base = std::strrchr(sel, '/');
    base = base ? base + 1 : sel;
    if (std::strncmp(base, "video", 5) == 0) {
      char* end = nullptr;
      const long n = std::strtol(base + 5, &end, 10);
      if (*end == '\0')
        for (int i = 0; i < cam.nodeCount; ++i)
          if (cam.nodeNumbers[i] == n) return c;
    }
  }
  if (list.count == 0)
    return Status::error(Errc::NotFound, "no RealSense D435/D435i found (VID 8086, PID 0B07/0B3A under "
                                         "/sys/class/video4linux); is it plugged in and is uvcvideo loaded?");
  if (automatic) {
    const D435Camera& cam = list.cameras[0];
    return Status::error(Errc::NotFound, "D435 at %s is incomplete: depth node %s, colour node %s%s%s",
                         cam.usbPath, cam.depthNode[0] ? cam.depthNode : "missing",
                         cam.colorNode[0] ? cam.colorNode : "missing", cam.problem[0] ? "; " : "", cam.problem);
  }
  return Status::error(Errc::NotFound, "device \"%s\" is not a node, USB path or serial of any of the %d D435(s) found",
                       sel, list.count);
}

}  // namespace cuboid
