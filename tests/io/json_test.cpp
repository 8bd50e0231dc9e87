// SPDX-License-Identifier: MIT
// The JSON reader (grammar, escapes, limits, positions) and the number/string writers.
#include "io/json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "alloc_guard.h"
#include "test_util.h"

namespace cuboid::io::json {
namespace {

using test::bytesOf;

Result<Value> parseText(const std::string& s, const ParseOptions& o = {}) { return parse(bytesOf(s), o); }

TEST(Json, ParsesEveryType) {
  Result<Value> r = parseText(R"( {"a": [1, -2.5e3, 0], "b": {"c": true, "d": false, "e": null}, "s": "x"} )");
  ASSERT_TRUE(r.isOk()) << r.status().message();
  const Value& v = r.value();
  ASSERT_EQ(v.type, Type::Object);
  ASSERT_NE(v.find("a"), nullptr);
  EXPECT_EQ(v.find("a")->items.size(), 3u);
  EXPECT_EQ(v.find("a")->items[1].number, -2500.0);
  EXPECT_EQ(v.find("b")->find("c")->boolean, true);
  EXPECT_EQ(v.find("b")->find("e")->type, Type::Null);
  EXPECT_EQ(v.find("s")->string, "x");
  EXPECT_EQ(v.find("zz"), nullptr);
  // Members keep file order.
  EXPECT_EQ(v.members[0].first, "a");
  EXPECT_EQ(v.members[2].first, "s");
}

TEST(Json, StringEscapes) {
  Result<Value> r = parseText(R"("q\"b\\s\/\b\f\n\r\t\u0041\u00e9\u20ac\ud83d\ude00")");
  ASSERT_TRUE(r.isOk()) << r.status().message();
  EXPECT_EQ(r->string, "q\"b\\s/\b\f\n\r\tA\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80");
}

TEST(Json, BadStringsAreReported) {
  EXPECT_ERROR_HAS(parseText(R"("a\x")").status(), "column 4", "invalid escape '\\x'");
  EXPECT_ERROR_HAS(parseText(R"("\u12G4")").status(), "invalid hex digit 'G'");
  EXPECT_ERROR_HAS(parseText(R"("\ud83d")").status(), "high surrogate");
  EXPECT_ERROR_HAS(parseText(R"("\ude00")").status(), "lone low surrogate");
  EXPECT_ERROR_HAS(parseText("\"tab\there\"").status(), "control character \\x09");
  const Status s = parseText("\"never closed").status();
  EXPECT_EQ(s.code(), Errc::Truncated);
  EXPECT_ERROR_HAS(s, "input ends inside a string");
}

TEST(Json, NumbersFollowTheGrammarAndAreExact) {
  EXPECT_EQ(parseText("0.1").value().number, 0.1);
  EXPECT_EQ(parseText("-0").value().number, 0.0);
  EXPECT_TRUE(std::signbit(parseText("-0").value().number));
  EXPECT_EQ(parseText("1E+2").value().number, 100.0);
  EXPECT_EQ(parseText("2.2250738585072014e-308").value().number, std::numeric_limits<double>::min());
  EXPECT_EQ(parseText("1e-400").value().number, 0.0);  // underflow rounds to zero, harmless
  EXPECT_ERROR_HAS(parseText("01").status(), "leading zero");
  EXPECT_ERROR_HAS(parseText("1.").status(), "no digits after '.'");
  EXPECT_ERROR_HAS(parseText("-").status(), "input ends inside a number");
  EXPECT_ERROR_HAS(parseText("-x").status(), "no digits after '-'");
  EXPECT_ERROR_HAS(parseText("1e").status(), "no digits in the exponent");
  EXPECT_ERROR_HAS(parseText("+1").status(), "unexpected '+'");
  EXPECT_ERROR_HAS(parseText(".5").status(), "unexpected '.'");
  EXPECT_ERROR_HAS(parseText("-1e309").status(), "beyond double range");
}

TEST(Json, SyntaxErrorsHaveLineAndColumn) {
  const Status s = parseText("{\n  \"a\": 1,\n  \"b\" 2\n}").status();
  EXPECT_EQ(s.code(), Errc::InvalidArgument);
  EXPECT_ERROR_HAS(s, "line 3, column 7", "expected ':' after key \"b\", got '2'");
  EXPECT_ERROR_HAS(parseText("[1 2]").status(), "line 1, column 4", "expected ',' or ']'");
  EXPECT_ERROR_HAS(parseText("{\"a\": 1,}").status(), "column 9", "expected a string key, got '}'");
  EXPECT_ERROR_HAS(parseText("{\"a\": 1} x").status(), "column 10", "after the value");
  EXPECT_ERROR_HAS(parseText("tru").status(), "input ends inside 'true'");
  EXPECT_ERROR_HAS(parseText("nul!").status(), "invalid literal");
  EXPECT_ERROR_HAS(parseText("").status(), "input ends where a value was expected");
  EXPECT_ERROR_HAS(parseText("{\"a\": 1, \"a\": 2}").status(), "column 10", "duplicate key \"a\"");
  EXPECT_ERROR_HAS(parseText("\x01").status(), "unexpected '\\x01'");
  ParseOptions o;
  o.firstLine = 40;
  EXPECT_ERROR_HAS(parseText("[1,,]", o).status(), "line 40, column 4");
}

TEST(Json, LimitsAreEnforced) {
  ParseOptions o;
  o.maxDepth = 4;
  EXPECT_TRUE(parseText("[[[[1]]]]", o).isOk());
  Status s = parseText("[[[[[1]]]]]", o).status();
  EXPECT_EQ(s.code(), Errc::OutOfRange);
  EXPECT_ERROR_HAS(s, "column 5", "nesting deeper than 4");
  // The default depth limit keeps a hostile file from exhausting the stack.
  EXPECT_ERROR_HAS(parseText(std::string(100000, '[')).status(), "nesting deeper than 32");
  o = ParseOptions{};
  o.maxBytes = 8;
  EXPECT_ERROR_HAS(parseText("[1, 2, 3, 4]", o).status(), "12 bytes exceeds the limit of 8");
  o = ParseOptions{};
  o.maxStringBytes = 4;
  EXPECT_ERROR_HAS(parseText("\"abcdefgh\"", o).status(), "string longer than 4 bytes");
  o = ParseOptions{};
  o.maxValues = 3;
  EXPECT_ERROR_HAS(parseText("[1, 2, 3]", o).status(), "more than 3 values");
}

TEST(Json, RefNamesPathsInErrors) {
  const Value v = parseText("{\n\"depth\": {\"fx\": \"a\", \"n\": 2.5, \"arr\": [1, 2]}\n}").value();
  const Ref root(v);
  double d = 0;
  EXPECT_ERROR_HAS(root["depth"]["fx"].get(&d), "line 2, column 17", "\"depth.fx\" must be a number, not string");
  EXPECT_ERROR_HAS(root["depth"]["fy"].get(&d), "missing key \"depth.fy\"");
  EXPECT_EQ(root["depth"]["fy"].get(&d).code(), Errc::NotFound);
  EXPECT_ERROR_HAS(root["nope"]["deeper"].get(&d), "missing key \"nope.deeper\"");
  std::int64_t i = 0;
  EXPECT_ERROR_HAS(root["depth"]["n"].getInt(&i, 0, 10), "\"depth.n\"", "= 2.5 must be an integer in 0..10");
  EXPECT_ERROR_HAS(root["depth"]["arr"].at(5).get(&d), "missing key \"depth.arr[5]\"");
  EXPECT_TRUE(root["depth"]["arr"].at(1).get(&d).isOk());
  EXPECT_EQ(d, 2.0);
  double three[3];
  EXPECT_ERROR_HAS(root["depth"]["arr"].getNumbers(three, 3), "must be an array of 3 numbers, got 2 elements");
  std::string str;
  EXPECT_TRUE(root["depth"]["fx"].get(&str).isOk());
  EXPECT_EQ(str, "a");
  d = 7;
  EXPECT_TRUE(root["depth"]["absent"].getOptional(&d).isOk());
  EXPECT_EQ(d, 7.0);
  EXPECT_FALSE(root["depth"]["fx"].getOptional(&d).isOk());
  const Value big = parseText("1e300").value();
  float f = 0;
  EXPECT_ERROR_HAS(Ref(big, "scale").get(&f), "\"scale\"", "beyond float range");
}

TEST(Json, FormatNumberIsShortestAndRoundTrips) {
  char buf[kMaxNumberChars];
  auto fmt = [&](double v) { return std::string(buf, formatNumber(buf, sizeof buf, v)); };
  EXPECT_EQ(fmt(0.001), "0.001");
  EXPECT_EQ(fmt(423.5), "423.5");
  EXPECT_EQ(fmt(0), "0");
  EXPECT_EQ(fmt(848), "848");
  // Integers with trailing zeros: %g with the fewest digits would write "6.4e+02", "1e+01".
  EXPECT_EQ(fmt(640), "640");
  EXPECT_EQ(fmt(480), "480");
  EXPECT_EQ(fmt(10), "10");
  EXPECT_EQ(fmt(-1200), "-1200");
  EXPECT_EQ(fmt(1e16), "10000000000000000");
  EXPECT_EQ(fmt(1e17), "1e+17");
  EXPECT_EQ(fmt(1e20), "1e+20");
  EXPECT_EQ(fmt(0.0003), "0.0003");
  EXPECT_EQ(fmt(0.00001), "1e-05");
  EXPECT_EQ(fmt(5e-06), "5e-06");
  EXPECT_EQ(fmt(-0.0), "-0");
  EXPECT_EQ(fmt(-0.000123456789012345), "-0.000123456789012345");
  EXPECT_EQ(fmt(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(fmt(std::nan("")), "null");
  EXPECT_EQ(fmt(-std::numeric_limits<double>::infinity()), "null");
  // Round trip over a spread of awkward doubles (own LCG: deterministic on every platform).
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  for (int k = 0; k < 2000; ++k) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    double v;
    std::uint64_t bits = state;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string s = fmt(v);
    const Result<Value> back = parseText(s);
    ASSERT_TRUE(back.isOk()) << s << ": " << back.status().message();
    EXPECT_EQ(back->number, v) << s;
  }
  EXPECT_EQ(formatNumber(buf, 2, 12345.0), 0u);
}

TEST(Json, FormatFixedHasFixedDecimals) {
  char buf[64];
  auto fmt = [&](double v, int d) { return std::string(buf, formatFixed(buf, sizeof buf, v, d)); };
  EXPECT_EQ(fmt(2.41, 4), "2.4100");
  EXPECT_EQ(fmt(0.8449, 3), "0.845");
  EXPECT_EQ(fmt(-0.00001, 4), "0.0000");
  EXPECT_EQ(fmt(-0.5, 1), "-0.5");
  EXPECT_EQ(fmt(12.0, 0), "12");
  EXPECT_EQ(fmt(std::nan(""), 4), "null");
}

TEST(Json, StringWriterEscapes) {
  std::string out;
  appendString(out, "a\"b\\c\nd\x01");
  EXPECT_EQ(out, "\"a\\\"b\\\\c\\u000ad\\u0001\"");
  EXPECT_EQ(parseText(out).value().string, "a\"b\\c\nd\x01");
  const std::string longName(500, 'x');
  out.clear();
  appendString(out, longName.c_str());
  EXPECT_EQ(out.size(), 502u);
  char small[4];
  EXPECT_EQ(formatString(small, sizeof small, "abcd"), 0u);
}

TEST(Json, FormattingDoesNotAllocate) {
  char buf[64];
  std::size_t total = 0;
  const std::size_t allocations = test::countAllocations([&] {
    for (int i = 0; i < 100; ++i) {
      total += formatNumber(buf, sizeof buf, 1.0 / (i + 3));
      total += formatFixed(buf, sizeof buf, 1e6 / (i + 3), 4);
      total += formatString(buf, sizeof buf, "orange");
    }
  });
  EXPECT_GT(total, 0u);
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace cuboid::io::json
