// SPDX-License-Identifier: MIT
// D435 calibration tables (D435.md 4.4-4.6): validate, parse, and turn into CameraCalibration.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cuboid/camera.h"
#include "cuboid/span.h"
#include "cuboid/status.h"

namespace cuboid {

/// CRC-32 as zlib computes it (reflected polynomial 0xEDB88320, init and final XOR ~0).
std::uint32_t crc32(ByteSpan bytes);

/// The 16-byte header every calibration table starts with (D435.md 4.4).
struct CalTableHeader {
  std::uint8_t versionMajor = 0, versionMinor = 0;  ///< version is big-endian major.minor
  std::uint16_t tableType = 0;                      ///< 25, 32, ...
  std::uint32_t tableSize = 0;                      ///< bytes after the header
  std::uint32_t param = 0;
  std::uint32_t crc = 0;                            ///< CRC-32 of the tableSize bytes after the header
};
constexpr std::size_t kCalHeaderSize = 16;

/// Checks and parses the header of table `what` ("coefficients table 25"): the reply must hold
/// 16 + tableSize bytes, tableType must be `expectedType`, tableSize at least `minBody`, and
/// the CRC must match. Errors name the table, the field, the byte offset and both values.
Result<CalTableHeader> parseTableHeader(ByteSpan table, std::uint16_t expectedType, std::size_t minBody,
                                        const char* what);

/// Rectified intrinsics of one depth resolution, pixels.
struct RectParams {
  float fx = 0, fy = 0, ppx = 0, ppy = 0;
};

/// Coefficients table (type 25) fields used here.
struct CoefficientsTable {
  CalTableHeader header;
  float baselineMm = 0;              ///< stereo baseline, mm (sign as stored, evidently negative)
  std::uint32_t distortionModel = 0; ///< 0 DS, 1 Brown
  RectParams rect[16];               ///< per resolution index, see kRectResolutions
};
/// Resolution of each rect_params index (D435.md 4.5); 0x0 = reserved.
struct RectResolution {
  int width, height;
};
extern const RectResolution kRectResolutions[16];

/// Parses table 25 (needs at least the 496-byte body through rect_params[15]).
Result<CoefficientsTable> parseCoefficientsTable(ByteSpan table);

/// RGB calibration table (type 32) fields used here.
struct RgbTable {
  CalTableHeader header;
  float intrinsicN[9] = {};       ///< normalized 3x3 as stored: fx_n [0], ppx_n [2], fy_n [4], ppy_n [5]
  float distortion[5] = {};       ///< k1 k2 p1 p2 k3 (inverse Brown-Conrady)
  std::uint16_t calibWidth = 0, calibHeight = 0;
  float rotationRect[9] = {};     ///< colour->depth rotation, column-major as stored
  float translationRectMm[3] = {};
};
/// Parses table 32 (body of at least 240 bytes, through translation_rect).
Result<RgbTable> parseRgbTable(ByteSpan table);

/// RECPARAMSGET records (20 bytes each: uint16 w, h; float fx, fy, ppx, ppy).
struct RecParamsList {
  static constexpr int kMax = 48;
  struct Item {
    int width = 0, height = 0;
    RectParams p;
  } items[kMax];
  int count = 0;
};
/// Parses the RECPARAMSGET payload: a whole number of records, sizes > 0, finite values.
Result<RecParamsList> parseRecParams(ByteSpan payload);

/// Depth intrinsics for a w x h stream (D435.md 4.5 derivation): the RECPARAMSGET record
/// when `rec` has one, else rect_params for that size, else the 1920x1080 entry scaled
/// (848x100 and 256x144 special cases). Model None (rectified, zero coefficients).
Result<Intrinsics> depthIntrinsics(int width, int height, const CoefficientsTable& coeffs, const RecParamsList* rec);

/// Colour intrinsics for a w x h stream by the aspect/crop rule (D435.md 4.6). Model
/// BrownConrady with the table's coefficients, or None when they are all zero.
Result<Intrinsics> colorIntrinsics(int width, int height, const RgbTable& rgb);

/// depth -> colour extrinsics: the inverse of colour -> depth (R = rotation_matrix_rect as
/// column-major, t = -0.001 * translation_rect metres). Row-major R as in camera.json.
Extrinsics depthToColorExtrinsics(const RgbTable& rgb);

/// Everything camera.json needs, validated with validateCalibration().
Result<CameraCalibration> buildCalibration(int depthWidth, int depthHeight, int colorWidth, int colorHeight,
                                           const CoefficientsTable& coeffs, const RgbTable& rgb,
                                           const RecParamsList* rec, double depthUnitsM);

// Writers (the inverse of the parsers) for the fake device and the fixtures. They fill
// header.tableSize and header.crc. Return bytes written, 0 when `out` is too small.
std::size_t encodeCoefficientsTable(const CoefficientsTable& t, MutableByteSpan out);  ///< 512 bytes
std::size_t encodeRgbTable(const RgbTable& t, MutableByteSpan out);                    ///< 256 bytes
std::size_t encodeRecParams(const RecParamsList& l, MutableByteSpan out);              ///< 20 a record

}  // namespace cuboid
