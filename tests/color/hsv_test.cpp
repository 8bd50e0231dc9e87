// SPDX-License-Identifier: MIT
// HSV, YUYV and class-table tests against double-precision references over all 2^24 inputs.
#include "color/hsv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "color/class_table.h"
#include "color_test_util.h"
#include "reference_impls.h"

namespace cuboid {
namespace {

TEST(Hsv, MatchesDoubleReferenceOnEveryRgb) {
  int worstH = 0, worstS = 0, worstV = 0;
  for (int r = 0; r < 256; ++r) {
    for (int g = 0; g < 256; ++g) {
      for (int b = 0; b < 256; ++b) {
        const Hsv8 p = rgbToHsv(r, g, b);
        double h, s, v;
        test::hsvReference(r, g, b, h, s, v);
        ASSERT_LT(p.h, 180) << r << "," << g << "," << b;
        double dh = std::fabs(p.h - h);
        dh = std::fmin(dh, 180.0 - dh);  // circular
        const int eh = static_cast<int>(std::ceil(dh - 1e-9));
        const int es = static_cast<int>(std::ceil(std::fabs(p.s - s) - 1e-9));
        const int ev = static_cast<int>(std::ceil(std::fabs(p.v - v) - 1e-9));
        worstH = eh > worstH ? eh : worstH;
        worstS = es > worstS ? es : worstS;
        worstV = ev > worstV ? ev : worstV;
        if (eh > 1 || es > 1 || ev > 0) {
          FAIL() << "rgb " << r << "," << g << "," << b << " -> " << int(p.h) << "," << int(p.s) << "," << int(p.v)
                 << " reference " << h << "," << s << "," << v;
        }
      }
    }
  }
  EXPECT_LE(worstH, 1);
  EXPECT_LE(worstS, 1);
  EXPECT_EQ(worstV, 0);
}

TEST(Hsv, KnownColours) {
  EXPECT_EQ(rgbToHsv(255, 0, 0).h, 0);
  EXPECT_EQ(rgbToHsv(0, 255, 0).h, 60);
  EXPECT_EQ(rgbToHsv(0, 0, 255).h, 120);
  EXPECT_EQ(rgbToHsv(255, 255, 0).h, 30);
  EXPECT_EQ(rgbToHsv(255, 0, 255).h, 150);
  EXPECT_EQ(rgbToHsv(255, 0, 255).s, 255);
  EXPECT_EQ(rgbToHsv(0, 0, 0).s, 0);
  EXPECT_EQ(rgbToHsv(77, 77, 77).s, 0);
  EXPECT_EQ(rgbToHsv(77, 77, 77).h, 0);
  EXPECT_EQ(rgbToHsv(77, 77, 77).v, 77);
  // Hue just below 360 degrees rounds to 180 and wraps to 0.
  EXPECT_EQ(rgbToHsv(255, 0, 1).h, 0);
  EXPECT_EQ(rgbToHsv(255, 0, 10).h, 179);  // -2.35 deg -> 178.8
  EXPECT_EQ(rgbToHsv(255, 0, 30).h, 176);  // -7.06 deg -> 176.5 -> 176.47
}

TEST(Yuv, MatchesDoubleReferenceOnEveryYuv) {
  for (int y = 0; y < 256; ++y) {
    for (int u = 0; u < 256; ++u) {
      for (int v = 0; v < 256; ++v) {
        const Rgb8 p = yuvToRgb(y, u, v);
        int r, g, b;
        test::yuvReference(y, u, v, r, g, b);
        if (std::abs(p.r - r) > 1 || std::abs(p.g - g) > 1 || std::abs(p.b - b) > 1)
          FAIL() << "yuv " << y << "," << u << "," << v << " -> " << int(p.r) << "," << int(p.g) << "," << int(p.b)
                 << " reference " << r << "," << g << "," << b;
      }
    }
  }
}

TEST(Yuv, ImageConversionPairsShareChroma) {
  // Two pixels: Y0 = 81, Y1 = 145, U = 90, V = 240 (BT.601 red-ish and brighter).
  const std::uint8_t bytes[4] = {81, 90, 145, 240};
  const ImageView<const std::uint8_t> yuyv{2, 1, 4, bytes};
  Image<Rgb8> rgb(2, 1);
  convertYuyvToRgb(yuyv, rgb.view());
  const Rgb8 a = yuvToRgb(81, 90, 240), b = yuvToRgb(145, 90, 240);
  EXPECT_EQ(rgb.at(0, 0).r, a.r);
  EXPECT_EQ(rgb.at(0, 0).b, a.b);
  EXPECT_EQ(rgb.at(1, 0).g, b.g);
  // Studio swing: Y=16 is black, Y=235 white.
  EXPECT_EQ(yuvToRgb(16, 128, 128).r, 0);
  EXPECT_EQ(yuvToRgb(235, 128, 128).g, 255);
}

std::vector<BrickClass> overlappingClasses() {
  // Two classes whose hue ranges overlap on 20..30, and a wrapping red with two boxes.
  std::vector<BrickClass> k(3);
  k[0].name = "a";
  k[0].hsv = {HsvBox{10, 30, 100, 255, 60, 255}};
  k[1].name = "b";
  k[1].hsv = {HsvBox{20, 40, 50, 255, 60, 255}};
  k[2].name = "red";
  k[2].hsv = {HsvBox{170, 5, 100, 255, 50, 255}, HsvBox{160, 169, 200, 255, 200, 255}};
  return k;
}

TEST(ClassTable, TableEqualsReferenceOnEveryRgbAndYuv) {
  for (const std::vector<BrickClass>& classes : {Config::defaults().classes, overlappingClasses()}) {
    ClassTable t;
    ASSERT_TRUE(t.configure(classes).isOk());
    for (int a = 0; a < 256; ++a) {
      for (int b = 0; b < 256; ++b) {
        for (int c = 0; c < 256; ++c) {
          const Hsv8 p = rgbToHsv(a, b, c);
          const int want = test::classifyReference(classes, p.h, p.s, p.v);
          if (t.labelRgb(a, b, c) != want) FAIL() << "rgb " << a << "," << b << "," << c << " want " << want;
          const Rgb8 q = yuvToRgb(a, b, c);
          const Hsv8 pq = rgbToHsv(q.r, q.g, q.b);
          if (t.labelYuv(a, b, c) != test::classifyReference(classes, pq.h, pq.s, pq.v))
            FAIL() << "yuv " << a << "," << b << "," << c;
        }
      }
    }
    EXPECT_LT(t.mixedCellFraction(), 0.5);
  }
  // Cells with the same 512 labels share one block: the default classes' RGB table is then
  // 0.55 MB (841 blocks for 4137 cells on a box boundary, and the cell offsets), not 2.2 MB,
  // and stays in a 1 MB L2 cache.
  ClassTable t;
  ASSERT_TRUE(t.configure(Config::defaults().classes).isOk());
  EXPECT_LT(t.rgbTableBytes(), std::size_t{1} << 20);
}

TEST(ClassTable, HueWrapsForRed) {
  ClassTable t;
  ASSERT_TRUE(t.configure(overlappingClasses()).isOk());
  EXPECT_EQ(t.classifyHsv(Hsv8{175, 200, 200}), 3);
  EXPECT_EQ(t.classifyHsv(Hsv8{0, 200, 200}), 3);
  EXPECT_EQ(t.classifyHsv(Hsv8{5, 200, 200}), 3);
  EXPECT_EQ(t.classifyHsv(Hsv8{6, 200, 200}), 0);
  EXPECT_EQ(t.classifyHsv(Hsv8{169, 150, 200}), 0);  // second box needs s >= 200
  EXPECT_EQ(t.classifyHsv(Hsv8{165, 220, 220}), 3);  // second box of the same class
  EXPECT_EQ(t.classifyHsv(Hsv8{100, 200, 200}), 0);
}

TEST(ClassTable, OverlapGoesToFirstClassInConfigOrder) {
  std::vector<BrickClass> k = overlappingClasses();
  ClassTable t;
  ASSERT_TRUE(t.configure(k).isOk());
  EXPECT_EQ(t.classifyHsv(Hsv8{25, 200, 200}), 1);  // both: first wins
  EXPECT_EQ(t.classifyHsv(Hsv8{25, 80, 200}), 2);   // only b's saturation range
  EXPECT_EQ(t.classifyHsv(Hsv8{35, 200, 200}), 2);
  std::swap(k[0], k[1]);
  ASSERT_TRUE(t.configure(k).isOk());
  EXPECT_EQ(t.classifyHsv(Hsv8{25, 200, 200}), 1);  // now b is first
  EXPECT_EQ(t.classifyHsv(Hsv8{15, 200, 200}), 2);
}

TEST(ClassTable, DefaultsRejectGreyWhiteAndDarkGround) {
  ClassTable t;
  ASSERT_TRUE(t.configure(Config::defaults().classes).isOk());
  EXPECT_EQ(t.labelRgb(128, 128, 128), 0);  // concrete
  EXPECT_EQ(t.labelRgb(250, 250, 250), 0);  // white plate / sky
  EXPECT_EQ(t.labelRgb(20, 10, 10), 0);     // shadow
  EXPECT_EQ(t.labelRgb(150, 120, 90), 0);   // sand / wood (low saturation)
  EXPECT_EQ(t.labelRgb(210, 30, 30), 1);    // red
  EXPECT_EQ(t.labelRgb(40, 180, 50), 2);    // green
  EXPECT_EQ(t.labelRgb(30, 60, 210), 3);    // blue
  EXPECT_EQ(t.labelRgb(250, 130, 20), 4);   // orange
}

TEST(ClassTable, ImageLabellingEqualsPerPixelLookupOnEveryColour) {
  // labelImage / labelYuyvImage use their own index paths (16 pixels a step, a pre-test);
  // they must give labelRgb / labelYuv for every input: every RGB colour
  // (test::labelImageMatchesEveryColour), and every YUV triple: one YUYV image per u,
  // v = row, the pair k holding y = 2k, 2k+1.
  for (const std::vector<BrickClass>& classes : {Config::defaults().classes, overlappingClasses()}) {
    ClassTable t;
    ASSERT_TRUE(t.configure(classes).isOk());
    EXPECT_TRUE(test::labelImageMatchesEveryColour(t));
    std::vector<std::uint8_t> yuyv(512 * 256);
    Image<std::uint8_t> yl(256, 256);
    const ImageView<const std::uint8_t> view{256, 256, 512, yuyv.data()};
    for (int u = 0; u < 256; ++u) {
      for (int v = 0; v < 256; ++v) {
        for (int k = 0; k < 128; ++k) {
          std::uint8_t* p = &yuyv[static_cast<std::size_t>(v * 512 + 4 * k)];
          p[0] = static_cast<std::uint8_t>(2 * k);
          p[1] = static_cast<std::uint8_t>(u);
          p[2] = static_cast<std::uint8_t>(2 * k + 1);
          p[3] = static_cast<std::uint8_t>(v);
        }
      }
      ASSERT_TRUE(t.labelYuyvImage(view, yl.view()));
      for (int v = 0; v < 256; ++v)
        for (int y = 0; y < 256; ++y)
          if (yl.at(y, v) != t.labelYuv(y, u, v)) FAIL() << "yuv " << y << "," << u << "," << v;
    }
  }
}

TEST(ClassTable, RejectsBadConfiguration) {
  ClassTable t;
  std::vector<BrickClass> none;
  Status s = t.configure(none);
  EXPECT_EQ(s.code(), Errc::InvalidArgument);
  std::vector<BrickClass> k = overlappingClasses();
  k[1].hsv[0].sMin = 300;
  s = t.configure(k);
  EXPECT_EQ(s.code(), Errc::OutOfRange);
  EXPECT_NE(std::string(s.message()).find("classes[1] (b).hsv[0]"), std::string::npos) << s.message();
  k = overlappingClasses();
  k[0].hsv.assign(70, HsvBox{});
  s = t.configure(k);
  EXPECT_EQ(s.code(), Errc::Unsupported);
}

}  // namespace
}  // namespace cuboid
