// SPDX-License-Identifier: MIT
// camera.json: the documented example parses, errors name key and line, round trips are exact.
#include "io/camera_json.h"

#include <gtest/gtest.h>

#include <string>

#include "test_util.h"

namespace cuboid::io {
namespace {

using test::bytesOf;

// The example of ../shared/RECORDING.md, verbatim.
const char* const kExample = R"({
  "depth_scale": 0.001,
  "depth": {"width": 848, "height": 480, "fx": 423.5, "fy": 423.5, "ppx": 421.6, "ppy": 240.3},
  "color": {"width": 640, "height": 360, "fx": 461.9, "fy": 461.6, "ppx": 320.4, "ppy": 179.2,
            "model": "brown_conrady", "coeffs": [0, 0, 0, 0, 0]},
  "depth_to_color": {"rotation": [1, 0, 0, 0, 1, 0, 0, 0, 1], "translation": [0.0149, 0.0003, 0.0002]}
}
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

Status parseError(const std::string& text) {
  Result<CameraCalibration> r = parseCameraJson(bytesOf(text));
  EXPECT_FALSE(r.isOk()) << "parsed: " << text;
  return r.status();
}

TEST(CameraJson, ParsesTheDocumentedExample) {
  Result<CameraCalibration> r = parseCameraJson(bytesOf(kExample));
  ASSERT_TRUE(r.isOk()) << r.status().message();
  const CameraCalibration& c = r.value();
  EXPECT_EQ(c.depthScaleM, 0.001);
  EXPECT_EQ(c.depth.width, 848);
  EXPECT_EQ(c.depth.height, 480);
  EXPECT_EQ(c.depth.ppx, 421.6);
  EXPECT_EQ(c.depth.model, DistortionModel::None);
  EXPECT_EQ(c.color.width, 640);
  EXPECT_EQ(c.color.fy, 461.6);
  EXPECT_EQ(c.color.model, DistortionModel::BrownConrady);
  EXPECT_EQ(c.depthToColor.translation[0], 0.0149);
  EXPECT_EQ(c.depthToColor.rotation[4], 1.0);
}

TEST(CameraJson, UnknownKeysAreIgnored) {
  const std::string text = replace(kExample, "\"depth_scale\"", "\"serial\": \"123\", \"extra\": {\"a\": [1, {}]}, \"depth_scale\"");
  EXPECT_TRUE(parseCameraJson(bytesOf(text)).isOk());
}

TEST(CameraJson, MissingKeysAreNamed) {
  EXPECT_ERROR_HAS(parseError(replace(kExample, "\"fx\": 423.5, ", "")), "missing key \"depth.fx\"");
  EXPECT_ERROR_HAS(parseError(replace(kExample, "\"depth_scale\": 0.001,", "")), "missing key \"depth_scale\"");
  EXPECT_ERROR_HAS(parseError(replace(kExample, "\"translation\": [0.0149, 0.0003, 0.0002]", "\"t\": 0")),
                   "missing key \"depth_to_color.translation\"", "line 6");
  EXPECT_ERROR_HAS(parseError("{}"), "missing key \"depth_scale\"");
}

TEST(CameraJson, WrongTypesAreNamedWithLine) {
  EXPECT_ERROR_HAS(parseError(replace(kExample, "\"fy\": 461.6", "\"fy\": \"461.6\"")), "line 4", "\"color.fy\"",
                   "must be a number, not string");
  EXPECT_ERROR_HAS(parseError(replace(kExample, "[1, 0, 0, 0, 1, 0, 0, 0, 1]", "[1, 0, 0, 0, 1, 0, 0, 0]")),
                   "\"depth_to_color.rotation\"", "9 numbers, got 8");
  EXPECT_ERROR_HAS(parseError(replace(kExample, "\"width\": 848", "\"width\": 848.5")), "\"depth.width\"",
                   "must be an integer in 1..32768");
  EXPECT_ERROR_HAS(parseError(replace(kExample, "\"height\": 360", "\"height\": 1e9")), "\"color.height\"");
  EXPECT_ERROR_HAS(parseError(replace(kExample, "\"brown_conrady\"", "\"kannala_brandt4\"")), "\"color.model\"",
                   "not a supported model");
  EXPECT_ERROR_HAS(parseError("[1, 2]"), "must be an object, not array");
}

TEST(CameraJson, RejectsNonPositiveFocalLengthsAndScale) {
  EXPECT_ERROR_HAS(parseError(replace(kExample, "\"fx\": 423.5", "\"fx\": 0")), "line 3", "\"depth.fx\"",
                   "not a positive focal length");
  EXPECT_ERROR_HAS(parseError(replace(kExample, "\"fy\": 461.6", "\"fy\": -461.6")), "\"color.fy\"");
  EXPECT_ERROR_HAS(parseError(replace(kExample, "0.001", "-0.001")), "\"depth_scale\"", "not positive");
}

TEST(CameraJson, RejectsNanAndInfinity) {
  // JSON has no NaN or Infinity literals; the parser refuses them and says where.
  EXPECT_ERROR_HAS(parseError(replace(kExample, "\"fx\": 423.5", "\"fx\": NaN")), "line 3", "unexpected 'N'");
  EXPECT_ERROR_HAS(parseError(replace(kExample, "\"fx\": 423.5", "\"fx\": Infinity")), "line 3");
  // A number beyond double range would become inf: rejected as out of range.
  const Status s = parseError(replace(kExample, "\"fx\": 423.5", "\"fx\": 1e999"));
  EXPECT_EQ(s.code(), Errc::OutOfRange);
  EXPECT_ERROR_HAS(s, "line 3", "1e999 is beyond double range");
}

TEST(CameraJson, RejectsARotationThatIsNotARotation) {
  EXPECT_ERROR_HAS(parseError(replace(kExample, "[1, 0, 0, 0, 1, 0, 0, 0, 1]", "[1, 0, 0, 0, 2, 0, 0, 0, 1]")),
                   "line 6", "depth_to_color.rotation is not a rotation");
  // A reflection is orthonormal but has determinant -1.
  EXPECT_ERROR_HAS(parseError(replace(kExample, "[1, 0, 0, 0, 1, 0, 0, 0, 1]", "[1, 0, 0, 0, 1, 0, 0, 0, -1]")),
                   "determinant");
}

TEST(CameraJson, RejectsTruncatedFile) {
  const std::string text(kExample);
  const Status s = parseError(text.substr(0, text.size() / 2));
  EXPECT_EQ(s.code(), Errc::Truncated);
  EXPECT_ERROR_HAS(s, "line 4", "input ends");
}

TEST(CameraJson, RoundTripIsExactAndByteIdentical) {
  CameraCalibration c = parseCameraJson(bytesOf(kExample)).value();
  // Awkward values: shortest repr must still round-trip exactly.
  c.color.coeffs[0] = 0.1 + 0.2;
  c.color.coeffs[4] = -1.2345678901234567e-7;
  c.depthToColor.translation[2] = 1.0 / 3.0;
  const double angle = 0.01;
  c.depthToColor.rotation[0] = std::cos(angle);
  c.depthToColor.rotation[1] = -std::sin(angle);
  c.depthToColor.rotation[3] = std::sin(angle);
  c.depthToColor.rotation[4] = std::cos(angle);
  const std::string w1 = writeCameraJson(c);
  Result<CameraCalibration> back = parseCameraJson(bytesOf(w1));
  ASSERT_TRUE(back.isOk()) << back.status().message() << "\n" << w1;
  EXPECT_EQ(back->color.coeffs[0], c.color.coeffs[0]);
  EXPECT_EQ(back->color.coeffs[4], c.color.coeffs[4]);
  EXPECT_EQ(back->depthToColor.translation[2], c.depthToColor.translation[2]);
  EXPECT_EQ(back->depthToColor.rotation[1], c.depthToColor.rotation[1]);
  EXPECT_EQ(back->depth.model, DistortionModel::None);
  EXPECT_EQ(back->color.model, DistortionModel::BrownConrady);
  EXPECT_EQ(writeCameraJson(back.value()), w1);
}

TEST(CameraJson, WriterOutputIsReadable) {
  const CameraCalibration c = parseCameraJson(bytesOf(kExample)).value();
  const std::string w = writeCameraJson(c);
  EXPECT_NE(w.find("\"depth_scale\": 0.001,"), std::string::npos) << w;
  EXPECT_NE(w.find("\"fx\": 423.5"), std::string::npos) << w;
  // Image sizes are integers in the text too (not "6.4e+02", which %g would write).
  EXPECT_NE(w.find("\"width\": 640, \"height\": 360"), std::string::npos) << w;
  EXPECT_NE(w.find("\"width\": 848, \"height\": 480"), std::string::npos) << w;
  EXPECT_NE(w.find("\"translation\": [0.0149, 0.0003, 0.0002]"), std::string::npos) << w;
}

}  // namespace
}  // namespace cuboid::io
