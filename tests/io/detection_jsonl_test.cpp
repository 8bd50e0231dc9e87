// SPDX-License-Identifier: MIT
// Detection lines: exact text, fixed precision, no allocation, capacity, parse and round trip.
#include "io/detection_jsonl.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "alloc_guard.h"
#include "test_util.h"

namespace cuboid::io {
namespace {

using test::bytesOf;

const char* const kNames[] = {"red", "green", "blue", "orange"};

std::string format(const FrameResult& r, std::size_t capacity = kMaxDetectionLine) {
  std::vector<unsigned char> buf(capacity);
  const std::size_t n = formatDetectionLine(r, Span<const char* const>(kNames), MutableByteSpan(buf.data(), buf.size()));
  return std::string(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
}

struct Sample {
  Detection det[2];
  Region reg[1];
  FrameResult result;
  Sample() {
    det[0].classId = 0;
    det[0].centerM[0] = 0.12f;
    det[0].centerM[1] = 0.3f;
    det[0].centerM[2] = 2.41f;
    det[0].pixel[0] = 301.5f;
    det[0].pixel[1] = 188.0f;
    det[0].sizeM[0] = 0.3f;
    det[0].sizeM[1] = 0.2f;
    det[0].yawRad = 0.31f;
    det[0].heightM = 0.2f;
    det[0].score = 0.97f;
    det[1].classId = 3;
    det[1].centerM[0] = -0.00001f;  // prints as 0.0000, never -0.0000
    det[1].centerM[2] = 10.5f;
    reg[0].classId = 2;
    reg[0].bbox[0] = 410;
    reg[0].bbox[1] = 80;
    reg[0].bbox[2] = 520;
    reg[0].bbox[3] = 130;
    result.frame = 7;
    result.ms = 0.84;
    result.detections = Span<const Detection>(det, 2);
    result.regions = Span<const Region>(reg, 1);
    result.stats.add(Counter::Candidates, 3);
    result.stats.add(Counter::DroppedRegions, 1);
  }
};

TEST(DetectionJsonl, ExactTextWithFixedPrecision) {
  const Sample s;
  EXPECT_EQ(format(s.result),
            "{\"frame\": 7, \"ms\": 0.840, \"detections\": ["
            "{\"color\": \"red\", \"center\": [0.1200, 0.3000, 2.4100], \"pixel\": [301.50, 188.00], "
            "\"size\": [0.3000, 0.2000], \"yaw\": 0.3100, \"height\": 0.2000, \"score\": 0.970}, "
            "{\"color\": \"orange\", \"center\": [0.0000, 0.0000, 10.5000], \"pixel\": [0.00, 0.00], "
            "\"size\": [0.0000, 0.0000], \"yaw\": 0.0000, \"height\": 0.0000, \"score\": 0.000}], "
            "\"regions\": [{\"color\": \"blue\", \"bbox\": [410, 80, 520, 130]}], "
            "\"stats\": {\"candidates\": 3, \"dropped_regions\": 1}}\n");
}

TEST(DetectionJsonl, EmptyFrameAndOddValues) {
  FrameResult r;
  r.frame = 123456;
  EXPECT_EQ(format(r), "{\"frame\": 123456, \"ms\": 0.000, \"detections\": [], \"regions\": [], \"stats\": {}}\n");
  Detection d;
  d.classId = 9;  // outside the names
  d.centerM[0] = std::numeric_limits<float>::quiet_NaN();
  d.score = std::numeric_limits<float>::infinity();
  r.detections = Span<const Detection>(&d, 1);
  const std::string line = format(r);
  EXPECT_NE(line.find("{\"color\": \"unknown\", \"center\": [null, 0.0000, 0.0000]"), std::string::npos) << line;
  EXPECT_NE(line.find("\"score\": null}"), std::string::npos) << line;
}

TEST(DetectionJsonl, TooSmallBufferGivesZero) {
  const Sample s;
  const std::string full = format(s.result);
  EXPECT_EQ(format(s.result, full.size()), full);
  EXPECT_EQ(format(s.result, full.size() - 1), "");
  EXPECT_EQ(format(s.result, 0), "");
}

TEST(DetectionJsonl, WorstCaseDefaultCapacitiesFit) {
  // 32 detections and 64 regions (the defaults) with the widest numbers and every counter.
  std::vector<Detection> dets(32);
  std::vector<Region> regs(64);
  const char* const longNames[] = {"abcdefghijklmnopqrstuvwxyz012345"};  // kMaxClassNameBytes
  for (Detection& d : dets) {
    d.classId = 0;
    for (float& v : d.centerM) v = -1e33f;
    for (float& v : d.pixel) v = -1e33f;
    for (float& v : d.sizeM) v = -1e33f;
    d.yawRad = d.heightM = d.score = -1e33f;
  }
  for (Region& g : regs) {
    g.classId = 0;
    for (int& v : g.bbox) v = std::numeric_limits<int>::min();
  }
  FrameResult r;
  r.frame = std::numeric_limits<std::uint32_t>::max();
  r.ms = -1e33;
  r.detections = Span<const Detection>(dets.data(), dets.size());
  r.regions = Span<const Region>(regs.data(), regs.size());
  for (std::uint32_t& c : r.stats.counters) c = std::numeric_limits<std::uint32_t>::max();
  std::vector<unsigned char> buf(kMaxDetectionLine);
  const std::size_t n =
      formatDetectionLine(r, Span<const char* const>(longNames), MutableByteSpan(buf.data(), buf.size()));
  EXPECT_GT(n, 0u);
  EXPECT_LE(n, detectionLineCapacity(32, 64));
  // And the text is valid: it parses back.
  Result<ParsedFrame> back = parseDetectionLine(ByteSpan(buf.data(), n));
  ASSERT_TRUE(back.isOk()) << back.status().message();
  EXPECT_EQ(back->detections.size(), 32u);
  EXPECT_EQ(back->stats.size(), static_cast<std::size_t>(Counter::kCount));
}

TEST(DetectionJsonl, FormattingDoesNotAllocate) {
  const Sample s;
  unsigned char buf[kMaxDetectionLine];
  std::size_t total = 0;
  const std::size_t allocations = test::countAllocations([&] {
    for (int i = 0; i < 100; ++i)
      total += formatDetectionLine(s.result, Span<const char* const>(kNames), MutableByteSpan(buf, sizeof buf));
  });
  EXPECT_GT(total, 0u);
  EXPECT_EQ(allocations, 0u);
}

TEST(DetectionJsonl, RoundTripIsByteIdentical) {
  const Sample s;
  const std::string w1 = format(s.result);
  Result<ParsedFrame> p = parseDetectionLine(bytesOf(w1));
  ASSERT_TRUE(p.isOk()) << p.status().message();
  EXPECT_EQ(p->frame, 7u);
  EXPECT_EQ(p->ms, 0.84);
  ASSERT_EQ(p->detections.size(), 2u);
  EXPECT_EQ(p->detections[0].color, "red");
  EXPECT_EQ(p->detections[0].center[2], 2.41);
  EXPECT_EQ(p->detections[0].score, 0.97);
  EXPECT_EQ(p->detections[1].color, "orange");
  ASSERT_EQ(p->regions.size(), 1u);
  EXPECT_EQ(p->regions[0].bbox[2], 520);
  ASSERT_EQ(p->stats.size(), 2u);
  EXPECT_EQ(p->stats[1].first, "dropped_regions");
  EXPECT_EQ(p->stats[1].second, 1.0);

  // Parsed -> Detection -> text again gives the same bytes (values are on the print grid).
  std::vector<Detection> dets(p->detections.size());
  for (std::size_t i = 0; i < dets.size(); ++i) {
    const ParsedDetection& q = p->detections[i];
    dets[i].classId = q.color == "red" ? 0 : 3;
    for (int k = 0; k < 3; ++k) dets[i].centerM[k] = static_cast<float>(q.center[k]);
    for (int k = 0; k < 2; ++k) dets[i].pixel[k] = static_cast<float>(q.pixel[k]);
    for (int k = 0; k < 2; ++k) dets[i].sizeM[k] = static_cast<float>(q.size[k]);
    dets[i].yawRad = static_cast<float>(q.yaw);
    dets[i].heightM = static_cast<float>(q.height);
    dets[i].score = static_cast<float>(q.score);
  }
  Region reg;
  reg.classId = 2;
  for (int k = 0; k < 4; ++k) reg.bbox[k] = p->regions[0].bbox[k];
  FrameResult again;
  again.frame = p->frame;
  again.ms = p->ms;
  again.detections = Span<const Detection>(dets.data(), dets.size());
  again.regions = Span<const Region>(&reg, 1);
  again.stats.add(Counter::Candidates, 3);
  again.stats.add(Counter::DroppedRegions, 1);
  EXPECT_EQ(format(again), w1);
}

TEST(DetectionJsonl, ParseErrorsNameKeys) {
  auto err = [](const std::string& s) { return parseDetectionLine(bytesOf(s), 5).status(); };
  EXPECT_ERROR_HAS(err("{\"detections\": []}"), "line 5", "missing key \"frame\"");
  EXPECT_ERROR_HAS(err("{\"frame\": 1, \"detections\": [{\"center\": [1, 2, 3]}]}"),
                   "missing key \"detections[0].color\"");
  EXPECT_ERROR_HAS(err("{\"frame\": 1, \"detections\": [{\"color\": \"red\"}]}"), "missing key \"detections[0].center\"");
  EXPECT_ERROR_HAS(err("{\"frame\": 1, \"detections\": [{\"color\": \"red\", \"center\": [1, 2, 3], \"yaw\": \"x\"}]}"),
                   "\"detections[0].yaw\" must be a number");
  EXPECT_ERROR_HAS(err("{\"frame\": 1, \"regions\": [{\"color\": \"red\", \"bbox\": [1, 2, 3]}]}"),
                   "\"regions[0].bbox\"", "4 integers, got 3");
  EXPECT_ERROR_HAS(err("{\"frame\": 1, \"stats\": {\"a\": true}}"), "\"stats.a\" must be a number");
  EXPECT_ERROR_HAS(err("{\"frame\": 1,"), "line 5", "input ends");
}

TEST(DetectionJsonl, MinimalLineAndWholeFile) {
  Result<ParsedFrame> p = parseDetectionLine(bytesOf("{\"frame\": 3, \"detections\": [{\"color\": \"red\", \"center\": [1, 2, 3]}]}"));
  ASSERT_TRUE(p.isOk()) << p.status().message();
  EXPECT_TRUE(std::isnan(p->ms));
  EXPECT_TRUE(std::isnan(p->detections[0].score));
  const std::string file = "{\"frame\": 0}\n\n{\"frame\": 1}\n{\"frame\": x}\n";
  Result<std::vector<ParsedFrame>> all = parseDetectionJsonl(bytesOf(file));
  EXPECT_ERROR_HAS(all.status(), "line 4, column 11");
  Result<std::vector<ParsedFrame>> ok = parseDetectionJsonl(bytesOf("{\"frame\": 0}\n\n{\"frame\": 1}\n"));
  ASSERT_TRUE(ok.isOk());
  EXPECT_EQ(ok->size(), 2u);
}

}  // namespace
}  // namespace cuboid::io
