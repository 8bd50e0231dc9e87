// SPDX-License-Identifier: MIT
// The hand-made files in fixtures/unit (see its README): foreign-style headers and truncation.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "io/camera_json.h"
#include "io/netpbm.h"
#include "test_paths.h"
#include "test_util.h"

namespace cuboid::io {
namespace {

using test::bytesOf;

std::string fixture(const char* name) {
  const std::string path = test::sourceDir() + "/fixtures/unit/" + name;
  std::string text;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  EXPECT_NE(f, nullptr) << path;
  if (f == nullptr) return text;
  char chunk[4096];
  std::size_t n;
  while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) text.append(chunk, n);
  std::fclose(f);
  return text;
}

TEST(Fixtures, GimpCommentPpm) {
  const std::string file = fixture("gimp_comment_2x1.ppm");
  ASSERT_EQ(file.size(), 56u);
  Image<Rgb8> img(2, 1);
  ASSERT_TRUE(decodePpm(bytesOf(file), img.view()).isOk());
  EXPECT_EQ(img.at(0, 0).r, 255);
  EXPECT_EQ(img.at(0, 0).g, 0);
  EXPECT_EQ(img.at(1, 0).g, 128);
  EXPECT_EQ(img.at(1, 0).b, 255);
}

TEST(Fixtures, CommentedDepthPgm) {
  const std::string file = fixture("commented_2x2.depth.pgm");
  Result<NetpbmHeader> h = parseNetpbmHeader(bytesOf(file));
  ASSERT_TRUE(h.isOk()) << h.status().message();
  EXPECT_EQ(h->dataOffset, 45u);
  Image<std::uint16_t> d(2, 2);
  ASSERT_TRUE(decodePgm16(bytesOf(file), d.view()).isOk());
  EXPECT_EQ(d.at(0, 0), 1000);
  EXPECT_EQ(d.at(1, 0), 0);
  EXPECT_EQ(d.at(0, 1), 3000);
  EXPECT_EQ(d.at(1, 1), 65535);
}

TEST(Fixtures, TruncatedDepthPgm) {
  Image<std::uint16_t> d(2, 2);
  const Status s = decodePgm16(bytesOf(fixture("truncated_2x2.depth.pgm")), d.view());
  EXPECT_EQ(s.code(), Errc::Truncated);
  EXPECT_ERROR_HAS(s, "byte 13", "raster needs 8 bytes, file has 3");
}

TEST(Fixtures, CameraExample) {
  Result<CameraCalibration> c = parseCameraJson(bytesOf(fixture("camera_example.json")));
  ASSERT_TRUE(c.isOk()) << c.status().message();
  EXPECT_EQ(c->depth.width, 848);
  EXPECT_EQ(c->color.model, DistortionModel::BrownConrady);
}

}  // namespace
}  // namespace cuboid::io
