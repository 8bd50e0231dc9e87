// SPDX-License-Identifier: MIT
// cuboid info: attached D435 cameras, their USB link, modes, firmware and calibration.
#include <cstdio>
#include <cstring>
#include <string>

#include "app/commands.h"
#include "app/live_device.h"
#include "drivers/d435_discovery.h"
#include "drivers/d435_source.h"
#include "drivers/v4l2_device.h"
#include "io/camera_json.h"

namespace cuboid::app {
namespace {

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: cuboid info [--device PATH|auto]\n"
               "\n"
               "Lists the attached RealSense D435/D435i cameras: USB link speed, video nodes, the\n"
               "modes each node offers, the firmware, and the calibration read from the device\n"
               "(as camera.json for the default live modes).\n"
               "\n"
               "  --device PATH|auto  only this camera: a /dev/videoN of it, its USB sysfs path or\n"
               "                      serial, or auto (default: all cameras)\n");
}

// Modes are printed grouped ("848x480@90/60/30") because uvcvideo enumerates each size with
// all its rates; a flat list of 60 modes per node would be unreadable.
// Collects the modes of one node as "WxH @a/b/c" groups per size, in enumeration order.
struct ModeText {
  std::string text;
  int lastW = -1, lastH = -1;
  std::uint32_t lastFourcc = 0;
};

void listModes(V4l2Device& dev, const char* label) {
  ModeText mt;
  int unknown = 0;
  Status s = dev.enumModes(
      [](const V4l2Mode& m, void* ctx) {
        auto* t = static_cast<ModeText*>(ctx);
        char buf[48];
        if (m.fourcc != t->lastFourcc) {
          char f[5];
          fourccName(m.fourcc, f);
          if (f[3] == ' ') f[3] = '\0';  // "Z16 " prints as "Z16"
          std::snprintf(buf, sizeof buf, "%s%s:", t->text.empty() ? "" : "\n      ", f);
          t->text += buf;
          t->lastFourcc = m.fourcc;
          t->lastW = -1;
        }
        if (m.width != t->lastW || m.height != t->lastH) {
          std::snprintf(buf, sizeof buf, " %dx%d@%d", m.width, m.height, m.fps);
          t->lastW = m.width;
          t->lastH = m.height;
        } else {
          std::snprintf(buf, sizeof buf, "/%d", m.fps);
        }
        t->text += buf;
      },
      &mt, &unknown);
  if (!s.isOk()) {
    std::printf("    %s modes: cannot enumerate: %s\n", label, s.message());
    return;
  }
  std::printf("    %s modes (%s): %s\n", label, dev.path(), mt.text.c_str());
  if (unknown > 0) std::printf("      (%d format(s) with an unknown GUID ignored)\n", unknown);
}

}  // namespace

int runInfo(int argc, char** argv) {
  const char* device = nullptr;
  const char* fakeDir = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      usage(stdout);
      return kExitOk;
    } else if (std::strcmp(argv[i], "--device") == 0 && i + 1 < argc) {
      device = argv[++i];
    } else if (std::strcmp(argv[i], "--fake-device") == 0 && i + 1 < argc) {
      fakeDir = argv[++i];  // test hook, see live_device.h
    } else {
      std::fprintf(stderr, "cuboid info: unknown or incomplete option \"%s\"\n\n", argv[i]);
      usage(stderr);
      return kExitUsage;
    }
  }
  LiveDevice live;
  Status ls = live.init(fakeDir);
  if (!ls.isOk()) {
    std::fprintf(stderr, "cuboid info: %s\n", ls.message());
    return kExitBadInput;
  }
  Sys& sys = live.sys();

  // Step 1: discovery (sysfs + QUERYCAP + ENUM_FMT).
  D435List list;
  Status ds = discoverD435(sys, list);
  if (!ds.isOk()) {
    std::fprintf(stderr, "cuboid info: %s\n", ds.message());
    return kExitBadInput;
  }
  int only = -1;
  if (device != nullptr && std::strcmp(device, "auto") != 0) {
    Result<int> sel = selectCamera(list, device);
    if (!sel.isOk()) {
      std::fprintf(stderr, "cuboid info: %s\n", sel.status().message());
      return kExitBadInput;
    }
    only = sel.value();
  }
  std::printf("cameras: %d\n", list.count);
  if (list.count == 0) {
    std::fprintf(stderr, "cuboid info: no RealSense D435/D435i found (VID 8086, PID 0B07/0B3A); see docs/CAMERA.md\n");
    return device != nullptr ? kExitBadInput : kExitOk;
  }
  int failures = 0;
  for (int c = 0; c < list.count; ++c) {
    if (only >= 0 && c != only) continue;
    const D435Camera& cam = list.cameras[c];
    std::printf("camera %d: %s (%04x:%04x) serial %s\n", c, cam.pid == kD435iPid ? "RealSense D435i" : "RealSense D435",
                cam.vid, cam.pid, cam.serial[0] ? cam.serial : "?");
    // Step 2: the link. USB 2 lacks 848x480 depth (D435.md 1), so say so up front.
    std::printf("  usb: %s, USB %s, %d Mbit/s%s\n", cam.usbPath, cam.usbVersion[0] ? cam.usbVersion : "?",
                cam.speedMbps, cam.usb3 ? "" : "  <- NOT USB 3: modes are limited, use a USB 3 port/cable");
    std::printf("  nodes: depth %s, colour %s (%d node(s): %d IR, %d metadata skipped)\n",
                cam.depthNode[0] ? cam.depthNode : "missing", cam.colorNode[0] ? cam.colorNode : "missing",
                cam.videoNodes, cam.irNodes, cam.metaNodes);
    if (cam.problem[0]) std::printf("  problem: %s\n", cam.problem);
    if (!cam.complete()) {
      ++failures;
      continue;
    }
    // Step 3: modes of both nodes.
    V4l2Device depth(sys), color(sys);
    Status od = depth.open(cam.depthNode);
    Status oc = color.open(cam.colorNode);
    if (!od.isOk() || !oc.isOk()) {
      std::printf("  cannot open: %s\n", od.isOk() ? oc.message() : od.message());
      ++failures;
      continue;
    }
    std::printf("  card: %s (driver %s, %s)\n", depth.card(), depth.driver(), depth.busInfo());
    listModes(depth, "depth");
    listModes(color, "colour");
    // Step 4: firmware and calibration over HWM (XU of the depth node); no streaming needed.
    D435Tables tables;
    Status ts = readD435Tables(sys, depth, cam.usbPath, false, tables);
    if (!ts.isOk()) {
      std::printf("  calibration: cannot read: %s\n", ts.message());
      ++failures;
      continue;
    }
    std::printf("  firmware: %s, optic serial %s, advanced mode %s, RECPARAMSGET %s\n", tables.firmware.versionText,
                tables.firmware.opticSerial, tables.advancedMode ? "on" : "off", tables.haveRec ? "yes" : "no");
    std::printf("  tables: coefficients v%u.%u (%u bytes), RGB v%u.%u (%u bytes, calibrated at %ux%u); baseline %.3f mm; "
                "depth units %g m\n",
                tables.coeffs.header.versionMajor, tables.coeffs.header.versionMinor, tables.coeffs.header.tableSize + 16,
                tables.rgb.header.versionMajor, tables.rgb.header.versionMinor, tables.rgb.header.tableSize + 16,
                tables.rgb.calibWidth, tables.rgb.calibHeight, static_cast<double>(tables.coeffs.baselineMm),
                tables.depthUnitsM);
    const D435Options def;
    const V4l2Mode& dm = cam.usb3 ? def.depth : def.depthUsb2;
    const V4l2Mode& cm = cam.usb3 ? def.color : def.colorUsb2;
    Result<CameraCalibration> calib = tables.calibrationFor(dm.width, dm.height, cm.width, cm.height);
    if (!calib.isOk()) {
      std::printf("  calibration: %s\n", calib.status().message());
      ++failures;
      continue;
    }
    std::printf("  camera.json for depth %dx%d@%d, colour %dx%d@%d:\n%s", dm.width, dm.height, dm.fps, cm.width,
                cm.height, cm.fps, io::writeCameraJson(calib.value()).c_str());
  }
  return failures == 0 ? kExitOk : kExitBadInput;
}

}  // namespace cuboid::app
