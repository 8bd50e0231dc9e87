// SPDX-License-Identifier: MIT
// The colour stage on the real RGB-D recordings of ../shared/realdata (no bricks; real colours).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "alloc_guard.h"
#include "color/color_stage.h"
#include "io/netpbm.h"
#include "test_paths.h"

namespace cuboid {
namespace {

std::vector<unsigned char> readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct Recording {
  const char* name;
  int frames;
};
constexpr Recording kRecordings[] = {
    {"pcl_box_on_carpet", 3}, {"pcl_mosd_boxes", 14}, {"pcl_tabletop_milk", 1}, {"pcl_tabletop_mug", 1}, {"tum_desk", 1},
};

TEST(ColorRealData, CandidatesAreWellFormedOnEveryFrame) {
  CUBOID_REALDATA_DIR_OR_SKIP(dir);
  const Config cfg = Config::defaults();
  ColorStage stage;
  ASSERT_TRUE(stage.configure(cfg, 640, 480).isOk());
  Image<Rgb8> img(640, 480);
  int frames = 0, redInMug = 0, opened = 0;
  for (const Recording& r : kRecordings) {
    for (int i = 0; i < r.frames; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "/%06d.color.ppm", i);
      const std::string path = dir + "/" + r.name + name;
      const std::vector<unsigned char> bytes = readFile(path);
      ASSERT_FALSE(bytes.empty()) << path;
      ASSERT_TRUE(io::decodePpm(ByteSpan(bytes.data(), bytes.size()), img.view()).isOk()) << path;
      Frame f;
      f.rgb = img.view().asConst();
      FrameStats stats;
      Span<const Candidate> c;
      // Real frames too: not one allocation.
      EXPECT_EQ(test::countAllocations([&] { c = stage.process(f, stats); }), 0u) << path;
      EXPECT_EQ(stats.get(Counter::UnopenedRegions), 0u) << path;  // step 3e's runs fit its table
      for (std::size_t k = 0; k < c.size(); ++k) {
        const Candidate& q = c[k];
        EXPECT_GE(q.areaPx, cfg.color.minAreaPx);
        // Ragged outlines pass only where the region fills its rectangle (step 3b').
        if (q.polygonVertices > cfg.color.maxPolygonVertices) {
          EXPECT_GE(static_cast<float>(q.areaPx), cfg.color.raggedMinFill * q.rect.lengthPx * q.rect.widthPx);
        }
        EXPECT_LE(q.roi[0], q.bbox[0]);
        EXPECT_GE(q.roi[2], q.bbox[2]);
        EXPECT_GE(q.bbox[0], 0);
        EXPECT_LT(q.bbox[3], 480);
        EXPECT_GE(q.rect.lengthPx, q.rect.widthPx);
        EXPECT_LE(q.rect.lengthPx * q.rect.widthPx, 1.01f * static_cast<float>((q.bbox[2] - q.bbox[0] + 1) * (q.bbox[3] - q.bbox[1] + 1)) + 2);
        EXPECT_GE(q.rect.lengthPx * q.rect.widthPx + 1, static_cast<float>(q.areaPx));
        if (q.opened) {
          // Found in a textured region (step 3e): its pixels stay in the class map.
          EXPECT_GE(q.componentId, static_cast<int>(stage.components().size()));
          int inMap = 0;
          for (int y = q.bbox[1]; y <= q.bbox[3]; ++y)
            for (int x = q.bbox[0]; x <= q.bbox[2]; ++x) inMap += stage.classMap().at(x, y) == q.classId + 1 ? 1 : 0;
          EXPECT_GE(inMap, q.areaPx);
          EXPECT_GE(static_cast<float>(q.areaPx), 0.72f * q.rect.lengthPx * q.rect.widthPx);
          ++opened;
        } else {
          EXPECT_EQ(stage.classMap().at(stage.components()[static_cast<std::size_t>(q.componentId)].startX,
                                        stage.components()[static_cast<std::size_t>(q.componentId)].startY),
                    q.classId + 1);
        }
        if (k > 0) {
          EXPECT_GE(c[k - 1].areaPx, q.areaPx);
        }
        if (std::string(r.name) == "pcl_tabletop_mug" && q.classId == 0) redInMug += q.areaPx;
      }
      ++frames;
    }
  }
  EXPECT_EQ(frames, 20);
  std::printf("[ real colour ] %d candidates found in textured regions (step 3e)\n", opened);
  // pcl_tabletop_mug paints pure red wherever it has no depth (realdata README): a large
  // red region must come out.
  EXPECT_GT(redInMug, 1000);
}

}  // namespace
}  // namespace cuboid
