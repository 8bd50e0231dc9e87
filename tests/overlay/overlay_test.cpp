// SPDX-License-Identifier: MIT
// Overlay: detections and regions are drawn where they are, in their class colour.
#include "overlay/overlay.h"

#include <gtest/gtest.h>

#include <cstring>

#include "alloc_guard.h"
#include "overlay/draw.h"

namespace cuboid::overlay {
namespace {

TEST(Overlay, DrawsRegionBoxAndDetectionInClassColours) {
  const Config config = Config::defaults();
  Image<Rgb8> color(200, 120);
  OverlayRenderer r;
  r.configure(200, 120);
  Region region;
  region.classId = config.classIndex("blue");
  region.bbox[0] = 20;
  region.bbox[1] = 60;
  region.bbox[2] = 60;
  region.bbox[3] = 100;
  Detection det;
  det.classId = config.classIndex("red");
  det.pixel[0] = 150;
  det.pixel[1] = 80;
  const float corners[4][2] = {{130, 70}, {170, 70}, {170, 90}, {130, 90}};
  std::memcpy(det.cornersPx, corners, sizeof corners);
  FrameResult result;
  result.regions = Span<const Region>(&region, 1);
  result.detections = Span<const Detection>(&det, 1);
  ByteSpan png;
  const std::size_t allocs = test::countAllocations(
      [&] { png = r.render(static_cast<const Image<Rgb8>&>(color).view(), result, config); });
  EXPECT_EQ(allocs, 0u);
  EXPECT_GT(png.size(), 200u * 120u * 3u);
  const ImageView<const Rgb8> img = r.image();
  const Rgb8 blue = config.classes[static_cast<std::size_t>(region.classId)].drawColor;
  const Rgb8 red = config.classes[static_cast<std::size_t>(det.classId)].drawColor;
  // Left edge of the region box, away from its label.
  EXPECT_EQ(img.at(20, 90).b, blue.b);
  EXPECT_EQ(img.at(20, 90).r, blue.r);
  // Bottom edge of the detection rectangle.
  EXPECT_EQ(img.at(140, 90).r, red.r);
  EXPECT_EQ(img.at(140, 90).g, red.g);
  // The inside of the box is the (black) image, untouched.
  EXPECT_EQ(img.at(40, 80).r, 0);
}

TEST(Overlay, WrongSizedInputGivesNoImage) {
  OverlayRenderer r;
  r.configure(10, 10);
  Image<Rgb8> color(11, 10);
  FrameResult result;
  EXPECT_TRUE(r.render(static_cast<const Image<Rgb8>&>(color).view(), result, Config::defaults()).empty());
}

TEST(Draw, TextInksPixelsAndClipsAtEdges) {
  Image<Rgb8> img(40, 12);
  const int end = drawText(img.view(), 1, 1, "red 1.5", Rgb8{255, 255, 255});
  EXPECT_EQ(end, 1 + 7 * 6);
  int inked = 0;
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 40; ++x) inked += img.at(x, y).r == 255;
  EXPECT_GT(inked, 30);
  // Far outside: nothing breaks.
  drawText(img.view(), -100, -100, "x", Rgb8{1, 2, 3});
  drawLine(img.view(), -1e9f, 0, 1e9f, 5, Rgb8{1, 2, 3}, 3);
  drawCross(img.view(), 39.5f, 11.5f, 20, Rgb8{9, 9, 9}, 5);
  SUCCEED();
}

}  // namespace
}  // namespace cuboid::overlay
