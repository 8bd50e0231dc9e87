// SPDX-License-Identifier: MIT
// ClassTable's labelImage pre-test and chunked look-up: never rejects a labelled colour, the
// SIMD test equals its scalar twin on every colour, and images of any width and row stride
// are labelled exactly as labelRgb() labels each pixel, for the defaults and odd configurations.
#include "color/class_table.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "color_test_util.h"
#include "reference_impls.h"

namespace cuboid {
namespace {

BrickClass klass(const char* name, std::vector<HsvBox> boxes) {
  BrickClass k;
  k.name = name;
  k.hsv = std::move(boxes);
  return k;
}

// Configurations that stress the pre-test's derivation: wide and wrapping hue boxes, a box
// over every hue, 64 boxes, low saturation and value floors, upper bounds below 255.
std::vector<std::vector<BrickClass>> oddConfigurations() {
  std::vector<std::vector<BrickClass>> all;
  all.push_back(Config::defaults().classes);
  all.push_back({klass("wide", {HsvBox{20, 150, 60, 255, 30, 255}}), klass("wrap", {HsvBox{100, 60, 200, 255, 200, 255}})});
  all.push_back({klass("allhues", {HsvBox{0, 180, 40, 255, 60, 255}})});
  all.push_back({klass("grey", {HsvBox{0, 180, 0, 30, 100, 200}}), klass("red", {HsvBox{170, 8, 90, 255, 50, 255}})});
  all.push_back({klass("dim", {HsvBox{30, 40, 5, 255, 0, 255}}), klass("band", {HsvBox{100, 110, 120, 140, 20, 90}})});
  std::vector<BrickClass> many;
  for (int k = 0; k < 8; ++k) {
    std::vector<HsvBox> boxes;
    for (int b = 0; b < 8; ++b) {
      const int h0 = (k * 23 + b * 7) % 180;
      boxes.push_back(HsvBox{h0, (h0 + 3 + b) % 180, 60 + 10 * b, 255 - 5 * k, 30 + 8 * k, 255});
    }
    many.push_back(klass(("many" + std::to_string(k)).c_str(), boxes));
  }
  all.push_back(many);
  return all;
}

// The labelling paths of this CPU: SSE2 (or NEON, or scalar) always, and AVX2 where the CPU
// has it. Each call of `check` runs with one of them selected on `t`; `path` names it.
template <typename Check>
void forEachPath(ClassTable& t, Check check) {
  t.setWideSimd(false);
  check("16-pixel");
  if (ClassTable::wideSimdSupported()) {
    t.setWideSimd(true);
    ASSERT_TRUE(t.wideSimd());
    check("AVX2");
  }
}

TEST(ClassTablePreTest, WideSimdIsOnWhereSupportedAndCanBeTurnedOff) {
  ClassTable t;
  ASSERT_TRUE(t.configure(Config::defaults().classes).isOk());
  EXPECT_EQ(t.wideSimd(), ClassTable::wideSimdSupported());
  t.setWideSimd(false);
  EXPECT_FALSE(t.wideSimd());
  t.setWideSimd(true);
  EXPECT_EQ(t.wideSimd(), ClassTable::wideSimdSupported());
#if defined(__x86_64__) && !defined(CUBOID_CLASS_TABLE_NO_AVX2) && !defined(CUBOID_CLASS_TABLE_SCALAR)
  // Said plainly rather than skipped: on an x86-64 CPU without AVX2 the tests below cover
  // the SSE2 path only.
  if (!ClassTable::wideSimdSupported()) std::printf("note: this CPU has no AVX2; only the SSE2 labelling path is tested\n");
#endif
}

TEST(ClassTablePreTest, NeverRejectsALabelledColourAndSimdEqualsScalar) {
  for (const std::vector<BrickClass>& classes : oddConfigurations()) {
    ClassTable t;
    ASSERT_TRUE(t.configure(classes).isOk());
    const ClassTable::PreTest pre = t.preTest();
    EXPECT_TRUE(pre.enabled) << classes[0].name;
    std::uint8_t chunk[48], wide[96];
    std::uint32_t previous = 0;
    long passed = 0;
    for (int r = 0; r < 256; ++r) {
      for (int g = 0; g < 256; ++g) {
        for (int b0 = 0; b0 < 256; b0 += 16) {
          std::uint32_t want = 0;
          for (int k = 0; k < 16; ++k) {
            const int b = b0 + k;
            chunk[3 * k] = static_cast<std::uint8_t>(r);
            chunk[3 * k + 1] = static_cast<std::uint8_t>(g);
            chunk[3 * k + 2] = static_cast<std::uint8_t>(b);
            const bool pass = ClassTable::preTestPasses(pre, r, g, b);
            if (t.labelRgb(r, g, b) != 0 && !pass)
              FAIL() << classes[0].name << ": labelled " << r << "," << g << "," << b << " rejected";
            want |= pass ? 1u << k : 0u;
            passed += pass;
          }
          const std::uint32_t got = t.preTestMask16(chunk);
          if (got != want) FAIL() << classes[0].name << ": simd " << got << " scalar " << want << " at " << r << "," << g << "," << b0;
          // The 32-pixel test (AVX2 where supported) on this chunk followed by the previous
          // one: both halves must equal the scalar twin.
          std::memcpy(wide + 48, chunk, 48);
          if (b0 > 0) {
            const std::uint32_t got32 = t.preTestMask32(wide);
            if (got32 != (previous | (want << 16)))
              FAIL() << classes[0].name << ": 32-pixel " << got32 << " scalar " << (previous | (want << 16)) << " at " << r << "," << g << "," << b0;
          }
          std::memcpy(wide, chunk, 48);
          previous = want;
        }
      }
    }
    // Informative: how much of the RGB cube the pre-test lets through.
    RecordProperty(classes[0].name + "_pass_fraction", std::to_string(static_cast<double>(passed) / (1 << 24)));
  }
}

TEST(ClassTablePreTest, DefaultsRejectGreyDarkAndPaleAndPassBrickColours) {
  ClassTable t;
  ASSERT_TRUE(t.configure(Config::defaults().classes).isOk());
  const ClassTable::PreTest pre = t.preTest();
  ASSERT_TRUE(pre.enabled);
  // The defaults' floors: v >= 40 and s >= 80 (green and blue) give vMin 40 and a cone a bit
  // wider than s = 80 (the derivation rounds towards passing).
  EXPECT_EQ(pre.vMin, 40);
  EXPECT_GE(pre.satK, 70);
  EXPECT_LE(pre.satK, 80);
  EXPECT_FALSE(ClassTable::preTestPasses(pre, 128, 128, 128));
  EXPECT_FALSE(ClassTable::preTestPasses(pre, 20, 10, 10));
  EXPECT_FALSE(ClassTable::preTestPasses(pre, 150, 130, 110));  // pale sand, s = 68
  EXPECT_TRUE(ClassTable::preTestPasses(pre, 210, 30, 30));
  EXPECT_TRUE(ClassTable::preTestPasses(pre, 40, 180, 50));
  // The limits by hue: sand (hue 15, s = 102) is orange's hue below orange's s >= 120, and
  // grass (hue 45) lies between orange (<= 25) and green (>= 56), however saturated.
  EXPECT_GT(pre.greenK, 0);
  EXPECT_GT(pre.redSatK, pre.satK);
  EXPECT_FALSE(ClassTable::preTestPasses(pre, 150, 120, 90));
  EXPECT_FALSE(ClassTable::preTestPasses(pre, 120, 180, 30));
  EXPECT_TRUE(ClassTable::preTestPasses(pre, 250, 140, 20));  // orange's swatch colour
  EXPECT_TRUE(ClassTable::preTestPasses(pre, 40, 200, 60));   // green's
  EXPECT_TRUE(ClassTable::preTestPasses(pre, 230, 40, 40));   // red's
}

// Labels an image through a view with the given row stride (bytes, >= 3 * width) and checks
// every pixel against labelRgb(). Pixels: runs of grey (rejected chunks), runs of brick
// colours and random colours, so chunks are rejected, accepted and skipped by the backoff.
void checkImage(const ClassTable& t, int width, int height, std::size_t stride, std::uint64_t seed) {
  std::vector<std::uint8_t> buf(stride * static_cast<std::size_t>(height) + 1, 0xA5);
  std::vector<std::uint8_t> lab(static_cast<std::size_t>(width + 3) * static_cast<std::size_t>(height), 0xEE);
  test::SplitMix64 rng(seed);
  for (int y = 0; y < height; ++y) {
    std::uint8_t* row = buf.data() + static_cast<std::size_t>(y) * stride;
    int x = 0;
    while (x < width) {
      const int run = 1 + rng.below(40), kind = rng.below(4);
      const Rgb8 brick[] = {{210, 30, 30}, {40, 180, 50}, {30, 60, 210}, {250, 130, 20}};
      const Rgb8 base = kind == 0 ? Rgb8{128, 128, 128} : brick[rng.below(4)];
      for (int i = 0; i < run && x < width; ++i, ++x) {
        std::uint8_t* p = row + 3 * x;
        if (kind == 3) {
          p[0] = static_cast<std::uint8_t>(rng.below(256));
          p[1] = static_cast<std::uint8_t>(rng.below(256));
          p[2] = static_cast<std::uint8_t>(rng.below(256));
        } else {
          p[0] = base.r;
          p[1] = base.g;
          p[2] = base.b;
        }
      }
    }
  }
  const ImageView<const Rgb8> in{width, height, stride, reinterpret_cast<const Rgb8*>(buf.data())};
  const std::size_t labStride = static_cast<std::size_t>(width + 3);
  const ImageView<std::uint8_t> out{width, height, labStride, lab.data()};
  std::vector<RowSpan> spans(static_cast<std::size_t>(height), RowSpan{-7, -7});
  t.labelImage(in, out, spans.data());
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* row = buf.data() + static_cast<std::size_t>(y) * stride;
    // Every label outside the row's span is 0 (the labeller reads only the span).
    const RowSpan span = spans[static_cast<std::size_t>(y)];
    ASSERT_TRUE(span.x0 >= 0 && span.x1 <= width && (span.x0 < span.x1 || (span.x0 == 0 && span.x1 == 0)))
        << "row " << y << " span " << span.x0 << ".." << span.x1;
    for (int x = 0; x < width; ++x) {
      ASSERT_EQ(out.at(x, y), t.labelRgb(row[3 * x], row[3 * x + 1], row[3 * x + 2]))
          << "w " << width << " stride " << stride << " at " << x << "," << y;
      if (x < span.x0 || x >= span.x1) {
        ASSERT_EQ(out.at(x, y), 0) << "label outside the span at " << x << "," << y;
      }
    }
    for (int x = width; x < width + 3; ++x) ASSERT_EQ(lab[static_cast<std::size_t>(y) * labStride + x], 0xEE) << "wrote past the row";
  }
}

TEST(ClassTablePreTest, ImagesOfAnyWidthAndStrideEqualPerPixelLookup) {
  for (const std::vector<BrickClass>& classes : oddConfigurations()) {
    ClassTable t;
    ASSERT_TRUE(t.configure(classes).isOk());
    forEachPath(t, [&](const char* path) {
      SCOPED_TRACE(path);
      std::uint64_t seed = 1;
      for (int width : {1, 2, 15, 16, 17, 31, 32, 33, 47, 48, 63, 64, 65, 100, 259, 640, 848}) {
        checkImage(t, width, 9, 3 * static_cast<std::size_t>(width), seed++);      // packed rows
        checkImage(t, width, 9, 3 * static_cast<std::size_t>(width) + 7, seed++);  // odd stride
      }
    });
  }
}

// The spans of grey ground with a red patch: a row of ground only has none; a row through
// the patch spans from the first chunk it looked up, the patch's, to the end of the last:
// on the 16-pixel path at most kMaxBackoff (16) chunks after the patch, on the AVX2 path
// (every chunk tested) the end of the patch's last chunk; a patch in the row's tail (not a
// whole chunk) spans just its pixels.
TEST(ClassTablePreTest, RowSpansHoldTheLookedUpChunksOnly) {
  ClassTable t;
  ASSERT_TRUE(t.configure(Config::defaults().classes).isOk());
  ASSERT_TRUE(t.preTest().enabled);
  const int w = 16 * 40 + 5, h = 6;
  Image<Rgb8> rgb(w, h);
  Image<std::uint8_t> lab(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) rgb.at(x, y) = Rgb8{128, 128, 128};
  for (int x = 100; x < 120; ++x) rgb.at(x, 2) = Rgb8{210, 30, 30};
  rgb.at(w - 3, 4) = Rgb8{210, 30, 30};
  forEachPath(t, [&](const char* path) {
    SCOPED_TRACE(path);
    std::vector<RowSpan> spans(static_cast<std::size_t>(h), RowSpan{-1, -1});
    t.labelImage(rgb.view().asConst(), lab.view(), spans.data());
    EXPECT_EQ(spans[0].x0, 0);
    EXPECT_EQ(spans[0].x1, 0);
    EXPECT_EQ(spans[2].x0, 96);  // chunk 6 holds column 100
    EXPECT_GE(spans[2].x1, 128);
    EXPECT_LE(spans[2].x1, t.wideSimd() ? 128 : 128 + 16 * 16);
    EXPECT_EQ(lab.at(100, 2), 1);  // red, the first class
    EXPECT_EQ(spans[4].x0, w - 3);
    EXPECT_EQ(spans[4].x1, w - 2);
  });
}

TEST(ClassTableYuyv, ImagesOfAnyEvenWidthAndStrideEqualPerPixelLookup) {
  // labelYuyvImage: 16 pixels a step plus a pair-wise tail; random Y, U, V.
  for (const std::vector<BrickClass>& classes : oddConfigurations()) {
    ClassTable t;
    ASSERT_TRUE(t.configure(classes).isOk());
    test::SplitMix64 rng(7);
    for (int width : {2, 4, 14, 16, 18, 30, 32, 34, 100, 258, 640}) {
      for (std::size_t pad : {std::size_t{0}, std::size_t{5}}) {
        const int height = 7;
        const std::size_t stride = 2 * static_cast<std::size_t>(width) + pad;
        std::vector<std::uint8_t> buf(stride * height, 0x5A);
        for (int y = 0; y < height; ++y)
          for (int x = 0; x < 2 * width; ++x) buf[static_cast<std::size_t>(y) * stride + x] = static_cast<std::uint8_t>(rng.below(256));
        const std::size_t labStride = static_cast<std::size_t>(width) + pad + 1;
        std::vector<std::uint8_t> lab(labStride * height, 0xEE);
        const ImageView<const std::uint8_t> in{width, height, stride, buf.data()};
        ASSERT_TRUE(t.labelYuyvImage(in, ImageView<std::uint8_t>{width, height, labStride, lab.data()}));
        for (int y = 0; y < height; ++y) {
          const std::uint8_t* row = buf.data() + static_cast<std::size_t>(y) * stride;
          for (int x = 0; x < width; ++x) {
            const std::uint8_t* pair = row + 4 * (x / 2);
            ASSERT_EQ(lab[static_cast<std::size_t>(y) * labStride + x], t.labelYuv(pair[(x & 1) * 2], pair[1], pair[3]))
                << "w " << width << " pad " << pad << " at " << x << "," << y;
          }
          for (std::size_t x = static_cast<std::size_t>(width); x < labStride; ++x)
            ASSERT_EQ(lab[static_cast<std::size_t>(y) * labStride + x], 0xEE) << "wrote past the row";
        }
      }
    }
  }
}

TEST(ClassTablePreTest, EveryColourThroughLabelImageForOddConfigurations) {
  // As ImageLabellingEqualsPerPixelLookupOnEveryColour (hsv_test), for the odd configurations.
  for (const std::vector<BrickClass>& classes : oddConfigurations()) {
    ClassTable t;
    ASSERT_TRUE(t.configure(classes).isOk());
    forEachPath(t, [&](const char* path) { EXPECT_TRUE(test::labelImageMatchesEveryColour(t)) << classes[0].name << ", " << path; });
  }
}

TEST(ClassTablePreTest, TableEqualsReferenceForOddConfigurations) {
  // The table (and so labelImage) against the box-scanning reference on every colour.
  for (const std::vector<BrickClass>& classes : oddConfigurations()) {
    ClassTable t;
    ASSERT_TRUE(t.configure(classes).isOk());
    for (int r = 0; r < 256; ++r)
      for (int g = 0; g < 256; ++g)
        for (int b = 0; b < 256; ++b) {
          const Hsv8 p = rgbToHsv(r, g, b);
          if (t.labelRgb(r, g, b) != test::classifyReference(classes, p.h, p.s, p.v))
            FAIL() << classes[0].name << " rgb " << r << "," << g << "," << b;
        }
  }
}

}  // namespace
}  // namespace cuboid
