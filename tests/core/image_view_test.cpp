// SPDX-License-Identifier: MIT
// Image / ImageView: strides, alignment, element access.
#include "cuboid/image_view.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace cuboid {
namespace {

TEST(Image, RowsAre64ByteAlignedAndZeroed) {
  Image<Rgb8> img(33, 4);
  EXPECT_EQ(img.strideBytes() % 64, 0u);
  EXPECT_GE(img.strideBytes(), 33u * 3);
  for (int y = 0; y < 4; ++y) {
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(img.row(y)) % 64, 0u);
    for (int x = 0; x < 33; ++x) EXPECT_EQ(img.at(x, y).g, 0);
  }
}

TEST(Image, WritesThroughViewAreSeen) {
  Image<std::uint16_t> img(5, 3);
  img.view().at(4, 2) = 777;
  EXPECT_EQ(img.at(4, 2), 777);
  ImageView<const std::uint16_t> c = static_cast<const Image<std::uint16_t>&>(img).view();
  EXPECT_EQ(c.at(4, 2), 777);
  EXPECT_TRUE(c.contains(4, 2));
  EXPECT_FALSE(c.contains(5, 2));
  EXPECT_FALSE(c.contains(-1, 0));
}

TEST(Image, NonPositiveSizeIsEmpty) {
  Image<std::uint8_t> img(0, 10);
  EXPECT_TRUE(img.empty());
  Image<std::uint8_t> img2(-3, -3);
  EXPECT_TRUE(img2.empty());
}

}  // namespace
}  // namespace cuboid
