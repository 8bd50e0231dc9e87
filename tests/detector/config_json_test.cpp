// SPDX-License-Identifier: MIT
// The configuration file: defaults file == built-in defaults, round trip, errors name keys.
#include "io/config_json.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "test_paths.h"

namespace cuboid::io {
namespace {

ByteSpan bytes(const std::string& s) { return ByteSpan(reinterpret_cast<const unsigned char*>(s.data()), s.size()); }

std::string message(const std::string& text) {
  Result<Config> r = parseConfigJson(bytes(text));
  return r.isOk() ? std::string("(ok)") : std::string(r.status().message());
}

TEST(ConfigJson, DocumentedDefaultFileIsTheBuiltInDefault) {
  std::ifstream in(test::sourceDir() + "/docs/default-config.json", std::ios::binary);
  ASSERT_TRUE(in) << "docs/default-config.json is missing";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string file = ss.str();
  // Byte for byte: the file is what the writer makes of the defaults...
  EXPECT_EQ(file, writeConfigJson(Config::defaults()))
      << "docs/default-config.json is stale: regenerate it with `cuboid config --defaults`";
  // ...and reading it gives the defaults back.
  Result<Config> parsed = parseConfigJson(bytes(file));
  ASSERT_TRUE(parsed.isOk()) << parsed.status().message();
  EXPECT_EQ(writeConfigJson(parsed.value()), file);
}

TEST(ConfigJson, EveryKeyIsDocumented) {
  // docs/CONFIG.md describes each key of the default file (as `key` in a table row).
  std::ifstream def(test::sourceDir() + "/docs/default-config.json", std::ios::binary);
  std::ifstream doc(test::sourceDir() + "/docs/CONFIG.md", std::ios::binary);
  ASSERT_TRUE(def) << "docs/default-config.json is missing";
  ASSERT_TRUE(doc) << "docs/CONFIG.md is missing";
  std::stringstream a, b;
  a << def.rdbuf();
  b << doc.rdbuf();
  const std::string file = a.str(), text = b.str();
  int keys = 0;
  for (std::size_t q = file.find('"'); q != std::string::npos; q = file.find('"', q + 1)) {
    const std::size_t e = file.find('"', q + 1);
    ASSERT_NE(e, std::string::npos);
    const std::string word = file.substr(q + 1, e - q - 1);
    q = e;
    if (e + 1 >= file.size() || file[e + 1] != ':') continue;  // a value (a class name), not a key
    ++keys;
    EXPECT_NE(text.find("| `" + word + "` |"), std::string::npos) << "docs/CONFIG.md does not describe \"" << word << "\"";
  }
  EXPECT_GT(keys, 50);
}

TEST(ConfigJson, EmptyObjectIsTheDefault) {
  Result<Config> r = parseConfigJson(bytes("{}"));
  ASSERT_TRUE(r.isOk()) << r.status().message();
  EXPECT_EQ(writeConfigJson(r.value()), writeConfigJson(Config::defaults()));
}

TEST(ConfigJson, ChangedValuesRoundTrip) {
  Config c = Config::defaults();
  c.color.minAreaPx = 123;
  c.geometry.seed = 4000000000u;
  c.geometry.minDepthM = 0.45f;
  c.capacities.maxRegions = 7;
  c.classes.resize(2);
  c.classes[1].name = "purple";
  c.classes[1].hsv = {HsvBox{130, 150, 60, 255, 40, 255}, HsvBox{0, 3, 200, 255, 200, 255}};
  c.classes[1].lengthM = 0.4f;
  const std::string text = writeConfigJson(c);
  Result<Config> r = parseConfigJson(bytes(text));
  ASSERT_TRUE(r.isOk()) << r.status().message();
  EXPECT_EQ(writeConfigJson(r.value()), text);
  EXPECT_EQ(r.value().classes[1].hsv.size(), 2u);
  EXPECT_EQ(r.value().geometry.seed, 4000000000u);
  EXPECT_FLOAT_EQ(r.value().geometry.minDepthM, 0.45f);
}

TEST(ConfigJson, UnknownKeysAreNamed) {
  EXPECT_NE(message("{\"colour\": {}}").find("\"colour\""), std::string::npos) << message("{\"colour\": {}}");
  const std::string m = message("{\"color\": {\"minArea\": 5}}");
  EXPECT_NE(m.find("color.minArea"), std::string::npos) << m;
  EXPECT_NE(m.find("not a known key"), std::string::npos) << m;
  const std::string k = message("{\"classes\": [{\"name\": \"red\", \"hsv\": [], \"size\": [1,1,1], \"weight\": 1}]}");
  EXPECT_NE(k.find("weight"), std::string::npos) << k;
}

TEST(ConfigJson, OutOfRangeAndWrongTypesAreNamed) {
  const std::string a = message("{\"color\": {\"voteMaxOverlap\": 1.5}}");
  EXPECT_NE(a.find("color.voteMaxOverlap"), std::string::npos) << a;
  const std::string b = message("{\"capacities\": {\"maxPlanes\": \"four\"}}");
  EXPECT_NE(b.find("capacities.maxPlanes"), std::string::npos) << b;
  const std::string c = message("{\"capacities\": {\"maxPlanes\": 2.5}}");
  EXPECT_NE(c.find("capacities.maxPlanes"), std::string::npos) << c;
  const std::string d = message(
      "{\"classes\": [{\"name\": \"red\", \"hsv\": [{\"h\": [0, 200], \"s\": [0, 255], \"v\": [0, 255]}], "
      "\"size\": [0.3, 0.2, 0.2]}]}");
  EXPECT_NE(d.find("classes[0].hsv[0].h"), std::string::npos) << d;
  const std::string e = message("{\"classes\": []}");
  EXPECT_NE(e.find("classes"), std::string::npos) << e;
}

TEST(ConfigJson, SyntaxErrorsHaveAPosition) {
  const std::string m = message("{\n  \"color\": {\n    \"minAreaPx\": 60,,\n  }\n}");
  EXPECT_NE(m.find("line 3"), std::string::npos) << m;
}

}  // namespace
}  // namespace cuboid::io
