// SPDX-License-Identifier: MIT
// HWM framing and transports (D435.md 4.1, 4.2), restated from the fact sheet, not copied.
#include "drivers/d435_hwm.h"

#include <linux/usb/video.h>

#include <cstdio>
#include <cstring>

#include "drivers/v4l2_device.h"

namespace cuboid {
namespace {

// All HWM fields are little-endian regardless of the host (D435.md 4.2); bytes are assembled
// explicitly so the code is right on big-endian hosts too.

void putU16(unsigned char* p, std::uint16_t v) {
  p[0] = static_cast<unsigned char>(v & 0xFF);
  p[1] = static_cast<unsigned char>(v >> 8);
}
void putU32(unsigned char* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<unsigned char>((v >> (8 * i)) & 0xFF);
}
std::uint32_t getU32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

}  // namespace

std::size_t encodeHwmRequest(const HwmCommand& cmd, MutableByteSpan out) {
  const std::size_t total = kHwmHeaderSize + cmd.data.size();
  if (total > kHwmBufferSize || out.size() < total) return 0;
  unsigned char* p = out.data();
  // length counts everything after the length and magic fields (total - 4).
  putU16(p, static_cast<std::uint16_t>(total - 4));
  putU16(p + 2, 0xCDAB);  // magic, bytes AB CD on the wire
  putU32(p + 4, static_cast<std::uint32_t>(cmd.opcode));
  for (int i = 0; i < 4; ++i) putU32(p + 8 + 4 * i, cmd.param[i]);
  if (!cmd.data.empty()) std::memcpy(p + kHwmHeaderSize, cmd.data.data(), cmd.data.size());
  return total;
}

// The firmware answers a failed command with a negative code in place of the opcode echo;
// naming it turns "0xffffffeb" into "NO_DATA_TO_RETURN", which is often benign (D435.md 7.8).
const char* hwmErrorName(std::int32_t code) {
  // Subset of librealsense's d400_hwmon_response names (D435.md 4.2).
  switch (code) {
    case -1: return "WRONG_COMMAND";
    case -2: return "START_NG_END_ADDR";
    case -3: return "ADDRESS_SPACE_NOT_ALIGNED";
    case -4: return "ADDRESS_SPACE_TOO_SMALL";
    case -5: return "READ_ONLY";
    case -6: return "WRONG_PARAMETER";
    case -7: return "HW_NOT_READY";
    case -21: return "NO_DATA_TO_RETURN";
    case -28: return "CALIBRATION_WRONG_TABLE_ID";
    default: return "unknown";
  }
}

// -1 (unknown command) and -21 (no data) mean "this firmware does not do that": Unsupported,
// so callers can fall back (e.g. RECPARAMSGET -> rect_params); anything else is an I/O fault.
Result<ByteSpan> decodeHwmReply(HwmOpcode sent, ByteSpan reply) {
  const auto op = static_cast<std::uint32_t>(sent);
  if (reply.size() < 4)
    return Status::error(Errc::Truncated, "hwm opcode 0x%02x: reply of %zu bytes, need at least 4 (opcode echo)", op,
                         reply.size());
  const std::uint32_t echo = getU32(reply.data());
  if (echo != op) {
    const auto code = static_cast<std::int32_t>(echo);
    const Errc e = (code == -1 || code == -21) ? Errc::Unsupported : Errc::Io;
    return Status::error(e, "hwm opcode 0x%02x: device answered error %d (%s)", op, code, hwmErrorName(code));
  }
  return reply.subspan(4);
}

Result<std::size_t> XuHwmTransport::transfer(ByteSpan request, MutableByteSpan reply) {
  if (request.size() > kHwmBufferSize)
    return Status::error(Errc::InvalidArgument, "hwm xu: request of %zu bytes exceeds %zu", request.size(),
                         kHwmBufferSize);
  // Step 1: SET_CUR with the packet zero-padded to exactly 1024 bytes (uvcvideo rejects
  // any other size for this control, D435.md 4.1).
  std::memset(buf_, 0, sizeof buf_);
  std::memcpy(buf_, request.data(), request.size());
  int r = dev_->xuQuery(kDepthXuUnit, kDepthXuHwmSelector, UVC_SET_CUR, buf_, kHwmBufferSize);
  if (r < 0)
    return Status::error(errcFromErrno(r), "hwm xu %s: UVCIOC_CTRL_QUERY SET_CUR unit 3 selector 1: %s", dev_->path(),
                         errnoName(r));
  // Step 2: GET_CUR reads the reply; the payload length (without the echo) is at 1020.
  std::memset(buf_, 0, sizeof buf_);
  r = dev_->xuQuery(kDepthXuUnit, kDepthXuHwmSelector, UVC_GET_CUR, buf_, kHwmBufferSize);
  if (r < 0)
    return Status::error(errcFromErrno(r), "hwm xu %s: UVCIOC_CTRL_QUERY GET_CUR unit 3 selector 1: %s", dev_->path(),
                         errnoName(r));
  const std::uint32_t len = getU32(buf_ + kHwmSizeOffset);
  if (len > kHwmSizeOffset - 4)
    return Status::error(Errc::InvalidArgument, "hwm xu %s: reply length %u at byte 1020 exceeds %zu", dev_->path(), len,
                         kHwmSizeOffset - 4);
  const std::size_t n = len + 4u;
  if (reply.size() < n)
    return Status::error(Errc::OutOfRange, "hwm xu: reply of %zu bytes does not fit %zu", n, reply.size());
  std::memcpy(reply.data(), buf_, n);
  return n;
}

// Lexicographic compare of major.minor.patch.build, as firmware gates are written
// (D435.md 7.13: RECPARAMSGET >= 5.11.9.5, advanced-mode depth units >= 5.6.3.0).
bool FirmwareInfo::atLeast(int a, int b, int c, int d) const {
  const int want[4] = {a, b, c, d};
  for (int i = 0; i < 4; ++i) {
    if (version[i] != want[i]) return version[i] > want[i];
  }
  return true;
}

// One request/reply round trip. The request and reply buffers are members, so commands
// never allocate; the returned payload aliases reply_ until the next command.
Result<ByteSpan> Hwm::command(const HwmCommand& cmd) {
  const std::size_t n = encodeHwmRequest(cmd, MutableByteSpan(request_, sizeof request_));
  if (n == 0) return Status::error(Errc::InvalidArgument, "hwm: command with %zu data bytes is too long", cmd.data.size());
  Result<std::size_t> got = transport_->transfer(ByteSpan(request_, n), MutableByteSpan(reply_, sizeof reply_));
  if (!got.isOk()) return got.status();
  return decodeHwmReply(cmd.opcode, ByteSpan(reply_, got.value()));
}

Result<FirmwareInfo> Hwm::readFirmwareInfo() {
  HwmCommand cmd;
  cmd.opcode = HwmOpcode::Gvd;
  Result<ByteSpan> r = command(cmd);
  if (!r.isOk()) return r.status();
  const ByteSpan p = r.value();
  // Offsets inside the GVD payload (D435.md 4.2); 179 bytes reach the IMU flag.
  if (p.size() < 179) return Status::error(Errc::Truncated, "hwm GVD: payload of %zu bytes, need 179", p.size());
  FirmwareInfo fw;
  // FW version bytes 12..15 are printed reversed: b15.b14.b13.b12.
  for (int i = 0; i < 4; ++i) fw.version[i] = p[static_cast<std::size_t>(15 - i)];
  std::snprintf(fw.versionText, sizeof fw.versionText, "%u.%u.%u.%u", fw.version[0], fw.version[1], fw.version[2],
                fw.version[3]);
  for (int i = 0; i < 6; ++i) {
    std::snprintf(fw.opticSerial + 2 * i, 3, "%02X", p[static_cast<std::size_t>(48 + i)]);
    std::snprintf(fw.asicSerial + 2 * i, 3, "%02X", p[static_cast<std::size_t>(64 + i)]);
  }
  fw.depthSensorType = p[166];
  fw.hasRgb = p[174] != 0;
  fw.hasImu = p[178] != 0;
  return fw;
}

Result<ByteSpan> Hwm::readCalibrationTable(std::uint32_t tableId) {
  HwmCommand cmd;
  cmd.opcode = HwmOpcode::GetIntCal;
  cmd.param[0] = tableId;
  Result<ByteSpan> r = command(cmd);
  if (!r.isOk()) {
    Status s = r.status();
    return s.withContext("GETINTCAL table %u", tableId);
  }
  return r;
}

// RECPARAMSGET takes no parameters; the payload is parsed by parseRecParams().
Result<ByteSpan> Hwm::readRectifiedParams() {
  HwmCommand cmd;
  cmd.opcode = HwmOpcode::RecParamsGet;
  return command(cmd);
}

// UAMG: the first payload byte is non-zero when advanced mode is enabled (D435.md 3).
Result<bool> Hwm::readAdvancedMode() {
  HwmCommand cmd;
  cmd.opcode = HwmOpcode::Uamg;
  Result<ByteSpan> r = command(cmd);
  if (!r.isOk()) return r.status();
  if (r.value().empty()) return Status::error(Errc::Truncated, "hwm UAMG: empty payload");
  return r.value()[0] != 0;
}

Result<double> Hwm::readDepthUnitsM() {
  HwmCommand cmd;
  cmd.opcode = HwmOpcode::GetAdv;
  cmd.param[0] = kAdvDepthTable;
  cmd.param[1] = 0;  // current values (1 = min, 2 = max)
  Result<ByteSpan> r = command(cmd);
  if (!r.isOk()) return r.status();
  const ByteSpan p = r.value();
  // Depth table: 5 x 32-bit, the first is depth units in micrometres (D435.md 3).
  if (p.size() < 20) return Status::error(Errc::Truncated, "hwm GET_ADV depth table: payload of %zu bytes, need 20", p.size());
  const std::uint32_t um = getU32(p.data());
  if (um == 0 || um > 10000)
    return Status::error(Errc::InvalidArgument, "hwm GET_ADV depth table: depth units %u um outside 1..10000", um);
  return static_cast<double>(um) * 1e-6;
}

}  // namespace cuboid
