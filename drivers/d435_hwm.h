// SPDX-License-Identifier: MIT
// D435 hardware-monitor (HWM) commands: packet framing, XU/USB transports, GVD, calibration reads.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cuboid/span.h"
#include "cuboid/status.h"

namespace cuboid {

class V4l2Device;

/// Sizes of the HWM channel (D435.md 4.1): every XU transfer is exactly 1024 bytes and the
/// reply's payload length sits at byte 1020.
constexpr std::size_t kHwmBufferSize = 1024;
constexpr std::size_t kHwmSizeOffset = 1020;
constexpr std::size_t kHwmHeaderSize = 24;  ///< request bytes before the optional data
constexpr std::uint8_t kDepthXuUnit = 3;    ///< depth extension unit id
constexpr std::uint8_t kDepthXuHwmSelector = 1;

/// Opcodes used here (D435.md 4.2, librealsense fw_cmd).
enum class HwmOpcode : std::uint32_t {
  Gvd = 0x10,           ///< camera details (FW version, serials)
  GetIntCal = 0x15,     ///< read a calibration table, param1 = table id
  SetAdv = 0x2B,
  GetAdv = 0x2C,        ///< advanced-mode tables, param1 = table (9 = depth table)
  Uamg = 0x30,          ///< is advanced mode on
  RecParamsGet = 0x7E,  ///< rectified depth intrinsics per resolution (FW >= 5.11.9.5)
};

/// Calibration table ids (GETINTCAL param1, D435.md 4.3).
constexpr std::uint32_t kTableCoefficients = 25;
constexpr std::uint32_t kTableRgb = 32;
constexpr std::uint32_t kAdvDepthTable = 9;  ///< GET_ADV param1: etDepthTableControl

/// One command. Parameters are little-endian on the wire; data follows the 24-byte header.
struct HwmCommand {
  HwmOpcode opcode = HwmOpcode::Gvd;
  std::uint32_t param[4] = {0, 0, 0, 0};
  ByteSpan data;
};

/// Writes the request packet (length = 20 + data, magic 0xCDAB, opcode, 4 params, data).
/// Returns its size, or 0 when `out` is smaller or the packet would exceed 1024 bytes.
std::size_t encodeHwmRequest(const HwmCommand& cmd, MutableByteSpan out);

/// Name of a device error code from a failed reply (-1 "WRONG_COMMAND", -21
/// "NO_DATA_TO_RETURN", ...) or "unknown".
const char* hwmErrorName(std::int32_t code);

/// Checks a reply (opcode echo + payload) against the sent opcode and returns the payload.
/// A different echo is the device's error code: Unsupported for -1/-21, Io otherwise, with
/// the opcode and the code's name in the message. Truncated when shorter than 4 bytes.
Result<ByteSpan> decodeHwmReply(HwmOpcode sent, ByteSpan reply);

/// Moves one request and its reply. Implementations: XU (uvcvideo, always there) and
/// libusb bulk (optional). Must not allocate.
class HwmTransport {
public:
  virtual ~HwmTransport() = default;
  /// Sends `request`, receives the reply (echo + payload) into `reply`; its byte count.
  virtual Result<std::size_t> transfer(ByteSpan request, MutableByteSpan reply) = 0;
  virtual const char* name() const = 0;
};

/// HWM over the depth extension unit: SET_CUR 1024 bytes, then GET_CUR 1024 bytes whose
/// uint32 at 1020 gives the payload length (D435.md 4.1). The node must be the depth node
/// (its VideoControl chain holds unit 3).
class XuHwmTransport final : public HwmTransport {
public:
  explicit XuHwmTransport(V4l2Device& depthNode) : dev_(&depthNode) {}
  Result<std::size_t> transfer(ByteSpan request, MutableByteSpan reply) override;
  const char* name() const override { return "xu"; }

private:
  V4l2Device* dev_;
  unsigned char buf_[kHwmBufferSize] = {};
};

/// Firmware facts from GVD (payload offsets, D435.md 4.2).
struct FirmwareInfo {
  std::uint8_t version[4] = {0, 0, 0, 0};  ///< major, minor, patch, build
  char versionText[24] = {};               ///< "5.13.0.50"
  char opticSerial[16] = {};               ///< 12 hex digits
  char asicSerial[16] = {};
  std::uint8_t depthSensorType = 0;        ///< 2 = global shutter (D435)
  bool hasRgb = false;
  bool hasImu = false;

  /// True when the firmware is at least a.b.c.d.
  bool atLeast(int a, int b, int c, int d) const;
};

/// Issues commands over a transport, with a fixed 1024-byte reply buffer (no heap). The
/// payload spans returned stay valid until the next command.
class Hwm {
public:
  explicit Hwm(HwmTransport& t) : transport_(&t) {}

  /// Sends one command; returns the payload after the opcode echo.
  Result<ByteSpan> command(const HwmCommand& cmd);

  Result<FirmwareInfo> readFirmwareInfo();
  /// GETINTCAL `tableId`: the raw table (16-byte header + body).
  Result<ByteSpan> readCalibrationTable(std::uint32_t tableId);
  /// RECPARAMSGET: raw 20-byte records.
  Result<ByteSpan> readRectifiedParams();
  /// UAMG: advanced mode enabled.
  Result<bool> readAdvancedMode();
  /// GET_ADV depth table (param1 9, param2 0 = current): depth units in metres
  /// (payload uint32 micrometres, D435.md 3). InvalidArgument when 0 or > 0.01 m.
  Result<double> readDepthUnitsM();

private:
  HwmTransport* transport_;
  unsigned char request_[kHwmBufferSize] = {};
  unsigned char reply_[kHwmBufferSize] = {};
};

}  // namespace cuboid
