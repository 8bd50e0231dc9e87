// SPDX-License-Identifier: MIT
// Calibration tables: CRC, header checks, layouts and the D435.md worked example (sec. 4.6).
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "drivers/d435_calibration.h"

namespace cuboid {
namespace {

// Bytes are laid out by hand at the offsets D435.md gives, independent of the encoders.
void putF(std::vector<unsigned char>& b, std::size_t off, float f) { std::memcpy(b.data() + off, &f, 4); }
void putU16(std::vector<unsigned char>& b, std::size_t off, std::uint16_t v) {
  b[off] = static_cast<unsigned char>(v & 0xFF);
  b[off + 1] = static_cast<unsigned char>(v >> 8);
}
void putU32(std::vector<unsigned char>& b, std::size_t off, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[off + static_cast<std::size_t>(i)] = static_cast<unsigned char>((v >> (8 * i)) & 0xFF);
}
void seal(std::vector<unsigned char>& b, std::uint16_t type) {
  b[0] = 3;  // version 3.0, big-endian
  b[1] = 0;
  putU16(b, 2, type);
  putU32(b, 4, static_cast<std::uint32_t>(b.size() - 16));
  putU32(b, 12, crc32(ByteSpan(b.data() + 16, b.size() - 16)));
}

// The RGB table of the worked example: normalized from the 1280x720 reference values.
std::vector<unsigned char> workedRgbTable() {
  std::vector<unsigned char> b(256, 0);
  putF(b, 16, static_cast<float>(908.09 / 640.0));       // fx_n
  putF(b, 24, static_cast<float>(646.97 / 640.0 - 1.0)); // ppx_n
  putF(b, 32, static_cast<float>(908.42 / 360.0));       // fy_n
  putF(b, 36, static_cast<float>(361.90 / 360.0 - 1.0)); // ppy_n
  putF(b, 48, 1.0f);
  putU16(b, 144, 1920);
  putU16(b, 146, 1080);
  putF(b, 184, 1.0f);  // identity rotation_matrix_rect
  putF(b, 200, 1.0f);
  putF(b, 216, 1.0f);
  putF(b, 220, 15.08f);  // translation_rect, mm
  putF(b, 224, 0.005f);
  putF(b, 228, 0.17f);
  seal(b, 32);
  return b;
}

std::vector<unsigned char> coefficientsTable() {
  std::vector<unsigned char> b(512, 0);
  putF(b, 160, -49.864f);
  // rect_params[3] = 848x480 at bytes 304..319; [0] = 1920x1080 at 256.
  putF(b, 304, 418.26f);
  putF(b, 308, 418.26f);
  putF(b, 312, 424.16f);
  putF(b, 316, 238.24f);
  putF(b, 256, 947.01f);
  putF(b, 260, 947.01f);
  putF(b, 264, 960.36f);
  putF(b, 268, 536.01f);
  seal(b, 25);
  return b;
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc32(ByteSpan(reinterpret_cast<const unsigned char*>(s), 9)), 0xCBF43926u);
  EXPECT_EQ(crc32(ByteSpan()), 0u);
}

TEST(RgbTable, ReproducesTheWorkedExampleIntrinsics) {
  const auto b = workedRgbTable();
  Result<RgbTable> t = parseRgbTable(ByteSpan(b.data(), b.size()));
  ASSERT_TRUE(t.isOk()) << t.status().message();
  // D435.md 4.6 / 6: 640x480 is a 4:3 crop: fx 605.39, fy 605.61, ppx 324.64, ppy 241.27.
  Result<Intrinsics> vga = colorIntrinsics(640, 480, t.value());
  ASSERT_TRUE(vga.isOk());
  EXPECT_NEAR(vga->fx, 605.39, 0.01);
  EXPECT_NEAR(vga->fy, 605.61, 0.01);
  EXPECT_NEAR(vga->ppx, 324.64, 0.01);
  EXPECT_NEAR(vga->ppy, 241.27, 0.01);
  EXPECT_EQ(vga->model, DistortionModel::None);
  // 640x360 (same aspect as the calibration): 454.04 / 454.21 / 323.48 / 180.95.
  Result<Intrinsics> q = colorIntrinsics(640, 360, t.value());
  ASSERT_TRUE(q.isOk());
  EXPECT_NEAR(q->fx, 454.04, 0.01);
  EXPECT_NEAR(q->fy, 454.21, 0.01);
  EXPECT_NEAR(q->ppx, 323.48, 0.01);
  EXPECT_NEAR(q->ppy, 180.95, 0.01);
  // 1920x1080: 1362.13 / 1362.63 / 970.45 / 542.85.
  Result<Intrinsics> fhd = colorIntrinsics(1920, 1080, t.value());
  ASSERT_TRUE(fhd.isOk());
  EXPECT_NEAR(fhd->fx, 1362.13, 0.01);
  EXPECT_NEAR(fhd->fy, 1362.63, 0.01);
  EXPECT_NEAR(fhd->ppx, 970.45, 0.01);
  EXPECT_NEAR(fhd->ppy, 542.85, 0.01);
}

TEST(RgbTable, WiderStreamScalesTheVerticalAxis) {
  const auto b = workedRgbTable();
  Result<RgbTable> t = parseRgbTable(ByteSpan(b.data(), b.size()));
  ASSERT_TRUE(t.isOk());
  // 848x100 colour does not exist, but the rule must take the "actual < calib" branch.
  Result<Intrinsics> wide = colorIntrinsics(1280, 360, t.value());
  ASSERT_TRUE(wide.isOk());
  EXPECT_NEAR(wide->fx, 908.09, 0.01);       // x unchanged
  EXPECT_NEAR(wide->fy, 908.42, 0.01);       // fy_n * 2 * 180 = same pixels as 720 rows
}

TEST(RgbTable, ExtrinsicsAreTheInverseOfColourToDepth) {
  auto b = workedRgbTable();
  // A rotation of 0.02 rad about z, column-major: col0 = (c, s, 0), col1 = (-s, c, 0).
  const float c = std::cos(0.02f), s = std::sin(0.02f);
  putF(b, 184, c);
  putF(b, 188, s);
  putF(b, 192, 0);
  putF(b, 196, -s);
  putF(b, 200, c);
  putF(b, 204, 0);
  seal(b, 32);
  Result<RgbTable> t = parseRgbTable(ByteSpan(b.data(), b.size()));
  ASSERT_TRUE(t.isOk()) << t.status().message();
  const Extrinsics d2c = depthToColorExtrinsics(t.value());
  // colour->depth as librealsense defines it: p' = M p + t, M(i,j) = f[j*3+i], t = -0.001 tr.
  Extrinsics c2d;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c2d.rotation[i * 3 + j] = static_cast<double>(t->rotationRect[j * 3 + i]);
  for (int i = 0; i < 3; ++i) c2d.translation[i] = -0.001 * static_cast<double>(t->translationRectMm[i]);
  const Eigen::Vector3f p(0.3f, -0.2f, 2.0f);
  const Eigen::Vector3f back = transformPoint(c2d, transformPoint(d2c, p));
  EXPECT_NEAR(back.x(), p.x(), 1e-5);
  EXPECT_NEAR(back.y(), p.y(), 1e-5);
  EXPECT_NEAR(back.z(), p.z(), 1e-5);
  // With R = I the depth->colour translation is +translation_rect in metres.
  const auto ib = workedRgbTable();
  Result<RgbTable> ti = parseRgbTable(ByteSpan(ib.data(), ib.size()));
  ASSERT_TRUE(ti.isOk());
  const Extrinsics e = depthToColorExtrinsics(ti.value());
  EXPECT_NEAR(e.translation[0], 0.01508, 1e-6);
  EXPECT_NEAR(e.translation[2], 0.00017, 1e-6);
}

TEST(CalTable, RejectsGarbageWithClearMessages) {
  auto b = workedRgbTable();
  b[100] ^= 0x01;  // one flipped bit in the body
  Result<RgbTable> crc = parseRgbTable(ByteSpan(b.data(), b.size()));
  ASSERT_FALSE(crc.isOk());
  EXPECT_NE(std::strstr(crc.status().message(), "CRC32 mismatch"), nullptr) << crc.status().message();

  auto good = workedRgbTable();
  Result<CoefficientsTable> wrongType = parseCoefficientsTable(ByteSpan(good.data(), good.size()));
  ASSERT_FALSE(wrongType.isOk());
  EXPECT_NE(std::strstr(wrongType.status().message(), "table_type 32 at byte 2, expected 25"), nullptr)
      << wrongType.status().message();

  Result<RgbTable> cut = parseRgbTable(ByteSpan(good.data(), 200));
  ASSERT_FALSE(cut.isOk());
  EXPECT_EQ(cut.status().code(), Errc::Truncated);
  EXPECT_NE(std::strstr(cut.status().message(), "only 184 bytes follow"), nullptr) << cut.status().message();

  Result<RgbTable> tiny = parseRgbTable(ByteSpan(good.data(), 10));
  EXPECT_EQ(tiny.status().code(), Errc::Truncated);

  std::vector<unsigned char> erased(256, 0xFF);
  Result<RgbTable> ff = parseRgbTable(ByteSpan(erased.data(), erased.size()));
  ASSERT_FALSE(ff.isOk());
  EXPECT_NE(std::strstr(ff.status().message(), "all 0xFF"), nullptr);

  // A valid CRC over nonsense values: the plausibility checks must still catch it.
  auto nan = workedRgbTable();
  putF(nan, 16, std::nanf(""));
  seal(nan, 32);
  Result<RgbTable> bad = parseRgbTable(ByteSpan(nan.data(), nan.size()));
  ASSERT_FALSE(bad.isOk());
  EXPECT_NE(std::strstr(bad.status().message(), "normalized focal"), nullptr) << bad.status().message();

  auto rot = workedRgbTable();
  putF(rot, 184, 2.0f);
  seal(rot, 32);
  Result<RgbTable> notRot = parseRgbTable(ByteSpan(rot.data(), rot.size()));
  ASSERT_FALSE(notRot.isOk());
  EXPECT_NE(std::strstr(notRot.status().message(), "not orthonormal"), nullptr);
}

TEST(CoefficientsTable, DepthIntrinsicsFollowTheDerivationOrder) {
  const auto b = coefficientsTable();
  Result<CoefficientsTable> t = parseCoefficientsTable(ByteSpan(b.data(), b.size()));
  ASSERT_TRUE(t.isOk()) << t.status().message();
  EXPECT_FLOAT_EQ(t->baselineMm, -49.864f);
  // rect_params[3] for 848x480.
  Result<Intrinsics> d = depthIntrinsics(848, 480, t.value(), nullptr);
  ASSERT_TRUE(d.isOk());
  EXPECT_NEAR(d->fx, 418.26, 1e-4);
  EXPECT_NEAR(d->ppy, 238.24, 1e-4);
  // RECPARAMSGET wins when it has the size.
  RecParamsList rec;
  rec.items[0].width = 848;
  rec.items[0].height = 480;
  rec.items[0].p = RectParams{420.5f, 420.0f, 423.0f, 239.0f};
  rec.count = 1;
  Result<Intrinsics> r = depthIntrinsics(848, 480, t.value(), &rec);
  ASSERT_TRUE(r.isOk());
  EXPECT_NEAR(r->fx, 420.5, 1e-4);
  // 848x100: the 848x480 entry with ppy - 190.
  Result<Intrinsics> strip = depthIntrinsics(848, 100, t.value(), nullptr);
  ASSERT_TRUE(strip.isOk());
  EXPECT_NEAR(strip->ppy, 238.24 - 190.0, 1e-4);
  // Not listed: 1920x1080 scaled (here 960x540 has a zero entry in this table, so use 96x54).
  Result<Intrinsics> small = depthIntrinsics(96, 54, t.value(), nullptr);
  ASSERT_TRUE(small.isOk());
  EXPECT_NEAR(small->fx, 947.01 * 96.0 / 1920.0, 1e-3);
  EXPECT_NEAR(small->fy, 947.01 * 54.0 / 1080.0, 1e-3);
  // A listed size with an all-zero entry is refused, not returned as fx 0.
  Result<Intrinsics> zero = depthIntrinsics(640, 360, t.value(), nullptr);
  EXPECT_FALSE(zero.isOk());
}

TEST(CoefficientsTable, RejectsShortTablesAndBadBaselines) {
  auto b = coefficientsTable();
  std::vector<unsigned char> shortTable(b.begin(), b.begin() + 300);
  seal(shortTable, 25);
  Result<CoefficientsTable> s = parseCoefficientsTable(ByteSpan(shortTable.data(), shortTable.size()));
  ASSERT_FALSE(s.isOk());
  EXPECT_NE(std::strstr(s.status().message(), "table_size 284 at byte 4, need at least 496"), nullptr)
      << s.status().message();
  putF(b, 160, 0.0f);
  seal(b, 25);
  Result<CoefficientsTable> z = parseCoefficientsTable(ByteSpan(b.data(), b.size()));
  ASSERT_FALSE(z.isOk());
  EXPECT_NE(std::strstr(z.status().message(), "baseline"), nullptr);
}

TEST(RecParams, ParsesRecordsAndRejectsPartialOnes) {
  std::vector<unsigned char> b(40, 0);
  putU16(b, 0, 848);
  putU16(b, 2, 480);
  putF(b, 4, 418.0f);
  putF(b, 8, 418.5f);
  putF(b, 12, 424.0f);
  putF(b, 16, 238.0f);
  putU16(b, 20, 640);
  putU16(b, 22, 480);
  putF(b, 24, 378.0f);
  putF(b, 28, 378.0f);
  putF(b, 32, 320.0f);
  putF(b, 36, 240.0f);
  Result<RecParamsList> l = parseRecParams(ByteSpan(b.data(), b.size()));
  ASSERT_TRUE(l.isOk());
  ASSERT_EQ(l->count, 2);
  EXPECT_EQ(l->items[1].width, 640);
  EXPECT_FLOAT_EQ(l->items[0].p.fy, 418.5f);
  Result<RecParamsList> part = parseRecParams(ByteSpan(b.data(), 30));
  EXPECT_FALSE(part.isOk());
  putF(b, 24, -1.0f);
  Result<RecParamsList> neg = parseRecParams(ByteSpan(b.data(), b.size()));
  ASSERT_FALSE(neg.isOk());
  EXPECT_NE(std::strstr(neg.status().message(), "record 1 (byte 20)"), nullptr) << neg.status().message();
}

TEST(Calibration, EncodersRoundTrip) {
  const auto b = workedRgbTable();
  Result<RgbTable> t = parseRgbTable(ByteSpan(b.data(), b.size()));
  ASSERT_TRUE(t.isOk());
  std::vector<unsigned char> out(256);
  ASSERT_EQ(encodeRgbTable(t.value(), MutableByteSpan(out.data(), out.size())), 256u);
  EXPECT_EQ(out, b);
  EXPECT_EQ(encodeRgbTable(t.value(), MutableByteSpan(out.data(), 100)), 0u);
}

}  // namespace
}  // namespace cuboid
