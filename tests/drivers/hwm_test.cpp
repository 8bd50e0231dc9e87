// SPDX-License-Identifier: MIT
// HWM framing (D435.md 4.2 worked examples), reply decoding and the XU transport on FakeSys.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "drivers/d435_hwm.h"
#include "drivers/v4l2_device.h"
#include "test_device.h"

namespace cuboid {
namespace {

std::vector<unsigned char> encode(HwmOpcode op, std::uint32_t p1 = 0, std::uint32_t p2 = 0) {
  HwmCommand c;
  c.opcode = op;
  c.param[0] = p1;
  c.param[1] = p2;
  std::vector<unsigned char> out(64, 0xEE);
  const std::size_t n = encodeHwmRequest(c, MutableByteSpan(out.data(), out.size()));
  out.resize(n);
  return out;
}

TEST(HwmFraming, MatchesTheWorkedExamples) {
  std::vector<unsigned char> gvd = {0x14, 0x00, 0xAB, 0xCD, 0x10, 0, 0, 0};
  gvd.resize(24, 0);
  EXPECT_EQ(encode(HwmOpcode::Gvd), gvd);
  std::vector<unsigned char> cal25 = {0x14, 0x00, 0xAB, 0xCD, 0x15, 0, 0, 0, 0x19, 0, 0, 0};
  cal25.resize(24, 0);
  EXPECT_EQ(encode(HwmOpcode::GetIntCal, 25), cal25);
  std::vector<unsigned char> cal32 = {0x14, 0x00, 0xAB, 0xCD, 0x15, 0, 0, 0, 0x20, 0, 0, 0};
  cal32.resize(24, 0);
  EXPECT_EQ(encode(HwmOpcode::GetIntCal, 32), cal32);
  std::vector<unsigned char> adv = {0x14, 0x00, 0xAB, 0xCD, 0x2C, 0, 0, 0, 0x09, 0, 0, 0};
  adv.resize(24, 0);
  EXPECT_EQ(encode(HwmOpcode::GetAdv, 9, 0), adv);
}

TEST(HwmFraming, DataExtendsTheLengthAndOversizeIsRefused) {
  const unsigned char data[20] = {1, 2, 3};
  HwmCommand c;
  c.opcode = HwmOpcode::SetAdv;
  c.data = ByteSpan(data, sizeof data);
  unsigned char out[64];
  ASSERT_EQ(encodeHwmRequest(c, MutableByteSpan(out, sizeof out)), 44u);
  EXPECT_EQ(out[0], 40);  // 20 + 20 data bytes
  EXPECT_EQ(out[24], 1);
  EXPECT_EQ(encodeHwmRequest(c, MutableByteSpan(out, 30)), 0u);
  std::vector<unsigned char> big(1001);
  c.data = ByteSpan(big.data(), big.size());
  std::vector<unsigned char> room(2048);
  EXPECT_EQ(encodeHwmRequest(c, MutableByteSpan(room.data(), room.size())), 0u);
}

TEST(HwmReply, ErrorEchoesAreNamed) {
  const unsigned char noData[4] = {0xEB, 0xFF, 0xFF, 0xFF};  // -21
  Result<ByteSpan> r = decodeHwmReply(HwmOpcode::RecParamsGet, ByteSpan(noData, 4));
  ASSERT_FALSE(r.isOk());
  EXPECT_EQ(r.status().code(), Errc::Unsupported);
  EXPECT_NE(std::strstr(r.status().message(), "0x7e"), nullptr) << r.status().message();
  EXPECT_NE(std::strstr(r.status().message(), "NO_DATA_TO_RETURN"), nullptr);
  const unsigned char notReady[4] = {0xF9, 0xFF, 0xFF, 0xFF};  // -7
  EXPECT_EQ(decodeHwmReply(HwmOpcode::Gvd, ByteSpan(notReady, 4)).status().code(), Errc::Io);
  EXPECT_EQ(decodeHwmReply(HwmOpcode::Gvd, ByteSpan(notReady, 3)).status().code(), Errc::Truncated);
  const unsigned char ok[6] = {0x10, 0, 0, 0, 7, 8};
  Result<ByteSpan> p = decodeHwmReply(HwmOpcode::Gvd, ByteSpan(ok, 6));
  ASSERT_TRUE(p.isOk());
  EXPECT_EQ(p->size(), 2u);
  EXPECT_EQ((*p.operator->())[0], 7);
}

// A transport that answers one canned reply and records the request.
class CannedTransport final : public HwmTransport {
public:
  std::vector<unsigned char> answer, lastRequest;
  Result<std::size_t> transfer(ByteSpan request, MutableByteSpan reply) override {
    lastRequest.assign(request.begin(), request.end());
    std::memcpy(reply.data(), answer.data(), answer.size());
    return answer.size();
  }
  const char* name() const override { return "canned"; }
};

TEST(Hwm, DepthUnitsAreMicrometres) {
  CannedTransport t;
  t.answer = {0x2C, 0, 0, 0, 0x64, 0, 0, 0};  // 100 um
  t.answer.resize(24, 0);
  Hwm hwm(t);
  Result<double> u = hwm.readDepthUnitsM();
  ASSERT_TRUE(u.isOk()) << u.status().message();
  EXPECT_DOUBLE_EQ(u.value(), 100e-6);
  EXPECT_EQ(t.lastRequest[8], 9);  // param1 = depth table
  t.answer[4] = 0;
  EXPECT_EQ(hwm.readDepthUnitsM().status().code(), Errc::InvalidArgument);
  t.answer.resize(10);
  EXPECT_EQ(hwm.readDepthUnitsM().status().code(), Errc::Truncated);
}

TEST(XuTransport, ReadsTheFakeDeviceTables) {
  auto sys = test::makeFakeD435();
  V4l2Device depth(*sys);
  ASSERT_TRUE(depth.open("/dev/video0").isOk());
  XuHwmTransport xu(depth);
  Hwm hwm(xu);
  Result<FirmwareInfo> fw = hwm.readFirmwareInfo();
  ASSERT_TRUE(fw.isOk()) << fw.status().message();
  EXPECT_STREQ(fw->versionText, "5.13.0.50");
  EXPECT_STREQ(fw->opticSerial, "FA4E00D43501");
  EXPECT_TRUE(fw->atLeast(5, 11, 9, 5));
  EXPECT_FALSE(fw->atLeast(5, 14, 0, 0));
  EXPECT_EQ(fw->depthSensorType, 2);
  EXPECT_TRUE(fw->hasRgb);
  Result<ByteSpan> t25 = hwm.readCalibrationTable(25);
  ASSERT_TRUE(t25.isOk());
  EXPECT_EQ(t25->size(), 512u);
  Result<ByteSpan> bad = hwm.readCalibrationTable(99);
  ASSERT_FALSE(bad.isOk());
  EXPECT_NE(std::strstr(bad.status().message(), "CALIBRATION_WRONG_TABLE_ID"), nullptr) << bad.status().message();
  EXPECT_NE(std::strstr(bad.status().message(), "GETINTCAL table 99"), nullptr);
  Result<double> units = hwm.readDepthUnitsM();
  ASSERT_TRUE(units.isOk());
  EXPECT_DOUBLE_EQ(units.value(), 0.001);
}

TEST(XuTransport, OnlyTheDepthNodeHasUnit3AndIoErrorsAreReported) {
  auto sys = test::makeFakeD435();
  V4l2Device color(*sys);
  ASSERT_TRUE(color.open("/dev/video4").isOk());
  XuHwmTransport xu(color);
  Hwm hwm(xu);
  Result<FirmwareInfo> fw = hwm.readFirmwareInfo();
  ASSERT_FALSE(fw.isOk());
  EXPECT_NE(std::strstr(fw.status().message(), "SET_CUR unit 3 selector 1: ENOENT"), nullptr) << fw.status().message();

  V4l2Device depth(*sys);
  ASSERT_TRUE(depth.open("/dev/video0").isOk());
  unsigned char small[64] = {};
  EXPECT_EQ(depth.xuQuery(3, 1, 0x01, small, sizeof small), -ENOBUFS);  // size must be 1024
  sys->faults.xuIoError = true;
  XuHwmTransport xu0(depth);
  Hwm hwm0(xu0);
  Result<FirmwareInfo> io = hwm0.readFirmwareInfo();
  ASSERT_FALSE(io.isOk());
  EXPECT_EQ(io.status().code(), Errc::DeviceLost);
}

}  // namespace
}  // namespace cuboid
