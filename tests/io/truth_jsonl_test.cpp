// SPDX-License-Identifier: MIT
// truth.jsonl: parsing, line-numbered errors, write -> read -> write byte identity.
#include "io/truth_jsonl.h"

#include <gtest/gtest.h>

#include <string>

#include "test_util.h"

namespace cuboid::io {
namespace {

using test::bytesOf;

Status parseError(const std::string& text) {
  Result<std::vector<TruthFrame>> r = parseTruthJsonl(bytesOf(text));
  EXPECT_FALSE(r.isOk()) << "parsed: " << text;
  return r.status();
}

TEST(TruthJsonl, ParsesTheDocumentedExample) {
  const std::string text =
      "{\"frame\": 0, \"bricks\": [{\"color\": \"red\", \"center\": [0.12, 0.30, 2.41], \"visible\": true}]}\n"
      "\n"
      "{\"frame\": 4, \"bricks\": []}\r\n";
  Result<std::vector<TruthFrame>> r = parseTruthJsonl(bytesOf(text));
  ASSERT_TRUE(r.isOk()) << r.status().message();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ(r.value()[0].frame, 0u);
  ASSERT_EQ(r.value()[0].bricks.size(), 1u);
  EXPECT_EQ(r.value()[0].bricks[0].color, "red");
  EXPECT_EQ(r.value()[0].bricks[0].center[2], 2.41);
  EXPECT_TRUE(r.value()[0].bricks[0].visible);
  EXPECT_EQ(r.value()[1].frame, 4u);
  EXPECT_TRUE(r.value()[1].bricks.empty());
}

TEST(TruthJsonl, EmptyFileHasNoFrames) {
  Result<std::vector<TruthFrame>> r = parseTruthJsonl(bytesOf(""));
  ASSERT_TRUE(r.isOk());
  EXPECT_TRUE(r->empty());
}

TEST(TruthJsonl, ErrorsNameLineAndKey) {
  const std::string good = "{\"frame\": 0, \"bricks\": []}\n";
  EXPECT_ERROR_HAS(parseError(good + "{\"bricks\": []}\n"), "line 2", "missing key \"frame\"");
  EXPECT_ERROR_HAS(parseError(good + "{\"frame\": 1, \"bricks\": [{\"color\": \"red\", \"visible\": true}]}\n"),
                   "line 2", "missing key \"bricks[0].center\"");
  EXPECT_ERROR_HAS(
      parseError(good + "{\"frame\": 1, \"bricks\": [{}, {\"color\": \"red\", \"center\": [1, 2], \"visible\": true}]}"),
      "missing key \"bricks[0].color\"");
  EXPECT_ERROR_HAS(
      parseError(good + "{\"frame\": 1, \"bricks\": [{\"color\": \"red\", \"center\": [1, 2], \"visible\": true}]}"),
      "line 2", "\"bricks[0].center\"", "3 numbers, got 2");
  EXPECT_ERROR_HAS(
      parseError(good + "{\"frame\": 1, \"bricks\": [{\"color\": \"red\", \"center\": [1, 2, 3], \"visible\": 1}]}"),
      "\"bricks[0].visible\"", "must be a boolean, not number");
  EXPECT_ERROR_HAS(parseError(good + "{\"frame\": -1, \"bricks\": []}"), "line 2", "\"frame\"", "integer");
  EXPECT_ERROR_HAS(parseError(good + "{\"frame\": 1, \"bricks\": [}\n"), "line 2, column 25", "unexpected '}'");
  EXPECT_ERROR_HAS(parseError(good + "{\"frame\": 1, \"bricks\": [\n"), "line 2", "input ends");
  EXPECT_ERROR_HAS(parseError(good + good), "line 2", "\"frame\" 0 does not follow frame 0");
}

TEST(TruthJsonl, RoundTripIsByteIdentical) {
  TruthFrame f;
  f.frame = 17;
  f.bricks.push_back({"red", {0.12, 0.3, 2.41}, true});
  f.bricks.push_back({"orange", {-1.0 / 3.0, 1e-9, 12.000000000000002}, false});
  f.bricks.push_back({"we\"ird\\name", {0, -0.0, 5}, true});
  TruthFrame g;
  g.frame = 18;
  const std::string w1 = writeTruthLine(f) + writeTruthLine(g);
  Result<std::vector<TruthFrame>> r = parseTruthJsonl(bytesOf(w1));
  ASSERT_TRUE(r.isOk()) << r.status().message() << "\n" << w1;
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ(r.value()[0].bricks[1].center[0], -1.0 / 3.0);
  EXPECT_EQ(r.value()[0].bricks[1].center[2], 12.000000000000002);
  EXPECT_EQ(r.value()[0].bricks[2].color, "we\"ird\\name");
  EXPECT_FALSE(r.value()[0].bricks[1].visible);
  EXPECT_EQ(writeTruthLine(r.value()[0]) + writeTruthLine(r.value()[1]), w1);
}

TEST(TruthJsonl, WriterMatchesTheDocumentedShape) {
  TruthFrame f;
  f.frame = 0;
  f.bricks.push_back({"red", {0.12, 0.30, 2.41}, true});
  EXPECT_EQ(writeTruthLine(f),
            "{\"frame\": 0, \"bricks\": [{\"color\": \"red\", \"center\": [0.12, 0.3, 2.41], \"visible\": true}]}\n");
  // Frame numbers with trailing zeros are written as integers ("1e+01" was written for 10).
  for (const std::uint32_t n : {10u, 20u, 100u, 1200u, 4000000000u}) {
    f.frame = n;
    f.bricks.clear();
    EXPECT_EQ(writeTruthLine(f), "{\"frame\": " + std::to_string(n) + ", \"bricks\": []}\n");
  }
}

}  // namespace
}  // namespace cuboid::io
