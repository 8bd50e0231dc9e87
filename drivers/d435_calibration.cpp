// SPDX-License-Identifier: MIT
// D435 calibration tables -> CameraCalibration. Layouts and rules from D435.md sec. 4 (which
// restates librealsense d400-private.{h,cpp}); the code is our own.
#include "drivers/d435_calibration.h"

#include <cmath>
#include <cstring>

namespace cuboid {
namespace {

// Tables are little-endian IEEE-754 (D435.md 4.4) except the big-endian version field.
// Floats are read through their bit pattern so an unaligned table is never dereferenced
// as float*.

std::uint32_t getU32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
std::uint16_t getU16(const unsigned char* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
float getF32(const unsigned char* p) {
  const std::uint32_t u = getU32(p);
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}
void putU32(unsigned char* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<unsigned char>((v >> (8 * i)) & 0xFF);
}
void putU16(unsigned char* p, std::uint16_t v) {
  p[0] = static_cast<unsigned char>(v & 0xFF);
  p[1] = static_cast<unsigned char>(v >> 8);
}
void putF32(unsigned char* p, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  putU32(p, u);
}

// The CRC covers exactly the bytes after the header (D435.md 4.4), so it is computed last.
void writeHeader(const CalTableHeader& h, std::uint16_t type, std::size_t total, unsigned char* p) {
  p[0] = h.versionMajor;  // big-endian version
  p[1] = h.versionMinor;
  putU16(p + 2, type);
  putU32(p + 4, static_cast<std::uint32_t>(total - kCalHeaderSize));
  putU32(p + 8, h.param);
  putU32(p + 12, crc32(ByteSpan(p + kCalHeaderSize, total - kCalHeaderSize)));
}

bool finite(float f) { return std::isfinite(f); }

}  // namespace

// rect_params index -> stream size, D435.md 4.5 (librealsense ds_rect_resolutions).
const RectResolution kRectResolutions[16] = {
    {1920, 1080}, {1280, 720}, {640, 480}, {848, 480}, {640, 360}, {424, 240}, {320, 240}, {480, 270},
    {1280, 800},  {960, 540},  {0, 0},     {0, 0},     {640, 400}, {576, 576}, {720, 720}, {1152, 1152}};

std::uint32_t crc32(ByteSpan bytes) {
  // Bitwise, table-free: tables are read once at start-up, speed does not matter here.
  std::uint32_t crc = 0xFFFFFFFFu;
  for (unsigned char b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

Result<CalTableHeader> parseTableHeader(ByteSpan table, std::uint16_t expectedType, std::size_t minBody,
                                        const char* what) {
  // Step 1: the header itself must be there.
  if (table.size() < kCalHeaderSize)
    return Status::error(Errc::Truncated, "%s: %zu bytes, shorter than the 16-byte header", what, table.size());
  const unsigned char* p = table.data();
  CalTableHeader h;
  h.versionMajor = p[0];
  h.versionMinor = p[1];
  h.tableType = getU16(p + 2);
  h.tableSize = getU32(p + 4);
  h.param = getU32(p + 8);
  h.crc = getU32(p + 12);
  // Step 2: erased flash reads as 0xFF everywhere; say so rather than reporting a CRC error.
  if (h.versionMajor == 0xFF && h.versionMinor == 0xFF && h.tableType == 0xFFFF)
    return Status::error(Errc::InvalidArgument, "%s: header is all 0xFF (table not programmed?)", what);
  // Step 3: type and size, then the CRC over exactly tableSize bytes after the header.
  if (h.tableType != expectedType)
    return Status::error(Errc::InvalidArgument, "%s: table_type %u at byte 2, expected %u", what, h.tableType,
                         expectedType);
  if (h.tableSize < minBody)
    return Status::error(Errc::InvalidArgument, "%s: table_size %u at byte 4, need at least %zu", what, h.tableSize,
                         minBody);
  if (static_cast<std::size_t>(h.tableSize) > table.size() - kCalHeaderSize)
    return Status::error(Errc::Truncated, "%s: table_size %u at byte 4 but only %zu bytes follow the header", what,
                         h.tableSize, table.size() - kCalHeaderSize);
  const std::uint32_t crc = crc32(table.subspan(kCalHeaderSize, h.tableSize));
  if (crc != h.crc)
    return Status::error(Errc::InvalidArgument, "%s: CRC32 mismatch (header at byte 12 says 0x%08x, data gives 0x%08x)",
                         what, h.crc, crc);
  return h;
}

// Table 25. Only the fields the depth stream needs are kept: rect_params (rectified
// intrinsics per resolution) and the baseline. The normalized left/right intrinsics and
// world rotations describe the unrectified imagers, which the depth stream never shows.
Result<CoefficientsTable> parseCoefficientsTable(ByteSpan table) {
  const char* what = "coefficients table 25";
  Result<CalTableHeader> h = parseTableHeader(table, 25, 512 - kCalHeaderSize, what);
  if (!h.isOk()) return h.status();
  const unsigned char* p = table.data();
  CoefficientsTable t;
  t.header = h.value();
  t.baselineMm = getF32(p + 160);
  t.distortionModel = getU32(p + 164);
  if (!finite(t.baselineMm) || std::fabs(t.baselineMm) < 1.0f || std::fabs(t.baselineMm) > 1000.0f)
    return Status::error(Errc::InvalidArgument, "%s: baseline %g mm at byte 160 is not plausible (1..1000)", what,
                         static_cast<double>(t.baselineMm));
  // rect_params[i] = 4 floats fx fy ppx ppy at 256 + 16 i (D435.md 4.5).
  for (int i = 0; i < 16; ++i) {
    const unsigned char* q = p + 256 + 16 * i;
    RectParams& r = t.rect[i];
    r.fx = getF32(q);
    r.fy = getF32(q + 4);
    r.ppx = getF32(q + 8);
    r.ppy = getF32(q + 12);
    if (!finite(r.fx) || !finite(r.fy) || !finite(r.ppx) || !finite(r.ppy))
      return Status::error(Errc::InvalidArgument, "%s: rect_params[%d] at byte %d is not finite", what, i, 256 + 16 * i);
  }
  return t;
}

// Table 32. The CRC guards against transport damage; the plausibility checks below guard
// against a table that is intact but wrong (erased, another type's layout, a bad flash).
Result<RgbTable> parseRgbTable(ByteSpan table) {
  const char* what = "RGB calibration table 32";
  Result<CalTableHeader> h = parseTableHeader(table, 32, 232 - kCalHeaderSize, what);
  if (!h.isOk()) return h.status();
  const unsigned char* p = table.data();
  RgbTable t;
  t.header = h.value();
  for (int i = 0; i < 9; ++i) t.intrinsicN[i] = getF32(p + 16 + 4 * i);
  for (int i = 0; i < 5; ++i) t.distortion[i] = getF32(p + 52 + 4 * i);
  t.calibWidth = getU16(p + 144);
  t.calibHeight = getU16(p + 146);
  for (int i = 0; i < 9; ++i) t.rotationRect[i] = getF32(p + 184 + 4 * i);
  for (int i = 0; i < 3; ++i) t.translationRectMm[i] = getF32(p + 220 + 4 * i);
  // Plausibility: normalized focal lengths are ~1..4 (f / (size/2)); principal point in [-1, 1].
  const float fxn = t.intrinsicN[0], ppxn = t.intrinsicN[2], fyn = t.intrinsicN[4], ppyn = t.intrinsicN[5];
  if (!finite(fxn) || !finite(fyn) || fxn <= 0.1f || fyn <= 0.1f || fxn > 20.0f || fyn > 20.0f)
    return Status::error(Errc::InvalidArgument, "%s: normalized focal lengths fx %g (byte 16), fy %g (byte 32) not plausible",
                         what, static_cast<double>(fxn), static_cast<double>(fyn));
  if (!finite(ppxn) || !finite(ppyn) || std::fabs(ppxn) > 1.0f || std::fabs(ppyn) > 1.0f)
    return Status::error(Errc::InvalidArgument, "%s: normalized principal point (%g, %g) at bytes 24/36 outside [-1, 1]",
                         what, static_cast<double>(ppxn), static_cast<double>(ppyn));
  for (int i = 0; i < 5; ++i)
    if (!finite(t.distortion[i]))
      return Status::error(Errc::InvalidArgument, "%s: distortion[%d] at byte %d is not finite", what, i, 52 + 4 * i);
  for (int i = 0; i < 3; ++i)
    if (!finite(t.translationRectMm[i]) || std::fabs(t.translationRectMm[i]) > 1000.0f)
      return Status::error(Errc::InvalidArgument, "%s: translation_rect[%d] = %g mm at byte %d not plausible", what, i,
                           static_cast<double>(t.translationRectMm[i]), 220 + 4 * i);
  // The rotation must be a rotation: checked here so the message can name the table.
  double r[9];
  for (int i = 0; i < 9; ++i) r[i] = static_cast<double>(t.rotationRect[i]);
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      double dot = 0;
      for (int k = 0; k < 3; ++k) dot += r[a * 3 + k] * r[b * 3 + k];
      if (!std::isfinite(dot) || std::fabs(dot - (a == b ? 1.0 : 0.0)) > 1e-3)
        return Status::error(Errc::InvalidArgument, "%s: rotation_matrix_rect at byte 184 is not orthonormal", what);
    }
  }
  return t;
}

// RECPARAMSGET has no header or CRC (D435.md 4.5): record count = payload / 20, and each
// record is checked on its own.
Result<RecParamsList> parseRecParams(ByteSpan payload) {
  constexpr std::size_t kRecord = 20;
  if (payload.empty() || payload.size() % kRecord != 0)
    return Status::error(Errc::InvalidArgument, "RECPARAMSGET: payload of %zu bytes is not a whole number of 20-byte records",
                         payload.size());
  RecParamsList l;
  const std::size_t n = payload.size() / kRecord;
  if (n > static_cast<std::size_t>(RecParamsList::kMax))
    return Status::error(Errc::OutOfRange, "RECPARAMSGET: %zu records, at most %d supported", n, RecParamsList::kMax);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char* q = payload.data() + i * kRecord;
    auto& it = l.items[l.count];
    it.width = getU16(q);
    it.height = getU16(q + 2);
    it.p.fx = getF32(q + 4);
    it.p.fy = getF32(q + 8);
    it.p.ppx = getF32(q + 12);
    it.p.ppy = getF32(q + 16);
    if (it.width == 0 || it.height == 0 || !finite(it.p.fx) || !finite(it.p.fy) || it.p.fx <= 0 || it.p.fy <= 0 ||
        !finite(it.p.ppx) || !finite(it.p.ppy))
      return Status::error(Errc::InvalidArgument, "RECPARAMSGET: record %zu (byte %zu) is invalid (%dx%d fx %g)", i,
                           i * kRecord, it.width, it.height, static_cast<double>(it.p.fx));
    ++l.count;
  }
  return l;
}

Result<Intrinsics> depthIntrinsics(int width, int height, const CoefficientsTable& coeffs, const RecParamsList* rec) {
  if (width <= 0 || height <= 0)
    return Status::error(Errc::InvalidArgument, "depth intrinsics: bad size %dx%d", width, height);
  Intrinsics in;
  in.width = width;
  in.height = height;
  in.model = DistortionModel::None;  // rectified stream: Brown-Conrady with zero coefficients
  auto set = [&in](const RectParams& r, double dppx, double dppy, double sx, double sy) {
    in.fx = static_cast<double>(r.fx) * sx;
    in.fy = static_cast<double>(r.fy) * sy;
    in.ppx = static_cast<double>(r.ppx) * sx + dppx;
    in.ppy = static_cast<double>(r.ppy) * sy + dppy;
  };
  // Step 1: RECPARAMSGET (FW >= 5.11.9.5) is preferred: it is the firmware's own answer.
  bool found = false;
  if (rec != nullptr) {
    for (int i = 0; i < rec->count && !found; ++i) {
      if (rec->items[i].width == width && rec->items[i].height == height) {
        set(rec->items[i].p, 0, 0, 1, 1);
        found = true;
      }
    }
  }
  // Step 2: rect_params of the coefficients table, used as stored (pixels).
  for (int i = 0; i < 16 && !found; ++i) {
    if (kRectResolutions[i].width == width && kRectResolutions[i].height == height) {
      set(coeffs.rect[i], 0, 0, 1, 1);
      found = true;
    }
  }
  // Step 3: special modes derived from a listed one, then plain scaling of 1920x1080.
  // 848x100 is a 100-row window of 848x480 (principal point moves up 190 rows); 256x144 is a
  // centred crop of 1920x1080 at full focal length (D435.md 4.5).
  if (!found && width == 848 && height == 100) {
    set(coeffs.rect[3], 0, -190, 1, 1);
    found = true;
  }
  if (!found && width == 256 && height == 144) {
    set(coeffs.rect[0], -832, -468, 1, 1);
    found = true;
  }
  if (!found) set(coeffs.rect[0], 0, 0, width / 1920.0, height / 1080.0);
  if (!(in.fx > 0) || !(in.fy > 0))
    return Status::error(Errc::InvalidArgument, "depth intrinsics for %dx%d: focal length %g/%g not positive", width,
                         height, in.fx, in.fy);
  return in;
}

// Colour intrinsics are stored normalized to [-1, 1] over the calibration image, so any
// stream size is derived from them; D435.md 4.6 gives the rule and its worked example.
Result<Intrinsics> colorIntrinsics(int width, int height, const RgbTable& rgb) {
  if (width <= 0 || height <= 0)
    return Status::error(Errc::InvalidArgument, "colour intrinsics: bad size %dx%d", width, height);
  // Offsets inside the stored 3x3 follow D435.md 4.6: fx_n [0], ppx_n [2], fy_n [4], ppy_n [5].
  double fxn = rgb.intrinsicN[0], ppxn = rgb.intrinsicN[2];
  double fyn = rgb.intrinsicN[4], ppyn = rgb.intrinsicN[5];
  // Step 1: the aspect rule. A stream narrower in aspect than the calibration is a crop of
  // the sensor: the scale grows along the cropped axis (D435.md 4.6).
  const double calib = (rgb.calibWidth == 0 || rgb.calibHeight == 0)
                           ? 9.0 / 16.0
                           : static_cast<double>(rgb.calibHeight) / static_cast<double>(rgb.calibWidth);
  const double actual = static_cast<double>(height) / static_cast<double>(width);
  if (actual < calib) {
    fyn *= calib / actual;
    ppyn *= calib / actual;
  } else {
    fxn *= actual / calib;
    ppxn *= actual / calib;
  }
  // Step 2: normalized [-1, 1] -> pixels.
  Intrinsics in;
  in.width = width;
  in.height = height;
  in.fx = fxn * width / 2.0;
  in.fy = fyn * height / 2.0;
  in.ppx = (1.0 + ppxn) * width / 2.0;
  in.ppy = (1.0 + ppyn) * height / 2.0;
  bool anyCoeff = false;
  for (int i = 0; i < 5; ++i) {
    in.coeffs[i] = static_cast<double>(rgb.distortion[i]);
    anyCoeff = anyCoeff || rgb.distortion[i] != 0.0f;
  }
  // \todo librealsense labels these "inverse Brown-Conrady" (for undistortion); our model
  // applies them when projecting. Identical for the usual all-zero D435 coefficients only.
  in.model = anyCoeff ? DistortionModel::BrownConrady : DistortionModel::None;
  return in;
}

// librealsense builds colour->depth from the rect fields and inverts it for depth->colour
// (D435.md 4.6, lrs: src/ds/d400/d400-private.cpp get_d400_color_stream_extrinsic).
Extrinsics depthToColorExtrinsics(const RgbTable& rgb) {
  // colour->depth: M(i,j) = f[j*3+i] (column-major), t = -0.001 * translation_rect.
  // depth->colour = (M^T, -M^T t). M^T(i,j) = f[i*3+j], i.e. the stored floats read row-major.
  Extrinsics e;
  double tcd[3];
  for (int i = 0; i < 3; ++i) tcd[i] = -0.001 * static_cast<double>(rgb.translationRectMm[i]);
  for (int i = 0; i < 9; ++i) e.rotation[i] = static_cast<double>(rgb.rotationRect[i]);
  for (int i = 0; i < 3; ++i) {
    double s = 0;
    for (int k = 0; k < 3; ++k) s += e.rotation[i * 3 + k] * tcd[k];
    e.translation[i] = -s;
  }
  return e;
}

// The validated result is what camera.json holds, so a recording and a live run use the
// same calibration type and checks.
Result<CameraCalibration> buildCalibration(int depthWidth, int depthHeight, int colorWidth, int colorHeight,
                                           const CoefficientsTable& coeffs, const RgbTable& rgb,
                                           const RecParamsList* rec, double depthUnitsM) {
  CameraCalibration c;
  c.depthScaleM = depthUnitsM;
  Result<Intrinsics> d = depthIntrinsics(depthWidth, depthHeight, coeffs, rec);
  if (!d.isOk()) return d.status();
  Result<Intrinsics> col = colorIntrinsics(colorWidth, colorHeight, rgb);
  if (!col.isOk()) return col.status();
  c.depth = d.value();
  c.color = col.value();
  c.depthToColor = depthToColorExtrinsics(rgb);
  Status s = validateCalibration(c);
  if (!s.isOk()) return s.withContext("device calibration");
  return c;
}

// Encoders: the inverse of the parsers, used by the fake device and the fixture generator.
// Reserved bytes are zero.
std::size_t encodeCoefficientsTable(const CoefficientsTable& t, MutableByteSpan out) {
  constexpr std::size_t kTotal = 512;
  if (out.size() < kTotal) return 0;
  unsigned char* p = out.data();
  std::memset(p, 0, kTotal);
  putF32(p + 160, t.baselineMm);
  putU32(p + 164, t.distortionModel);
  for (int i = 0; i < 16; ++i) {
    unsigned char* q = p + 256 + 16 * i;
    putF32(q, t.rect[i].fx);
    putF32(q + 4, t.rect[i].fy);
    putF32(q + 8, t.rect[i].ppx);
    putF32(q + 12, t.rect[i].ppy);
  }
  writeHeader(t.header, 25, kTotal, p);
  return kTotal;
}

std::size_t encodeRgbTable(const RgbTable& t, MutableByteSpan out) {
  constexpr std::size_t kTotal = 256;
  if (out.size() < kTotal) return 0;
  unsigned char* p = out.data();
  std::memset(p, 0, kTotal);
  for (int i = 0; i < 9; ++i) putF32(p + 16 + 4 * i, t.intrinsicN[i]);
  for (int i = 0; i < 5; ++i) putF32(p + 52 + 4 * i, t.distortion[i]);
  putU16(p + 144, t.calibWidth);
  putU16(p + 146, t.calibHeight);
  for (int i = 0; i < 9; ++i) putF32(p + 184 + 4 * i, t.rotationRect[i]);
  for (int i = 0; i < 3; ++i) putF32(p + 220 + 4 * i, t.translationRectMm[i]);
  writeHeader(t.header, 32, kTotal, p);
  return kTotal;
}

std::size_t encodeRecParams(const RecParamsList& l, MutableByteSpan out) {
  const std::size_t total = static_cast<std::size_t>(l.count) * 20;
  if (out.size() < total) return 0;
  for (int i = 0; i < l.count; ++i) {
    unsigned char* q = out.data() + 20 * i;
    putU16(q, static_cast<std::uint16_t>(l.items[i].width));
    putU16(q + 2, static_cast<std::uint16_t>(l.items[i].height));
    putF32(q + 4, l.items[i].p.fx);
    putF32(q + 8, l.items[i].p.fy);
    putF32(q + 12, l.items[i].p.ppx);
    putF32(q + 16, l.items[i].p.ppy);
  }
  return total;
}

}  // namespace cuboid
