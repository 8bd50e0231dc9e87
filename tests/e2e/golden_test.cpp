// SPDX-License-Identifier: MIT
// Golden end-to-end: every fixtures/<scene>/ with an expected.jsonl is detected again and
// must give the same lines (times aside) - on the host and, in the cross build, under qemu,
// which is how the ARM binary is held bit-identical to the host's.
#include <dirent.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "run_command.h"
#include "test_paths.h"

namespace cuboid::test {
namespace {

std::vector<std::string> goldenScenes() {
  std::vector<std::string> scenes;
  const std::string root = sourceDir() + "/fixtures";
  if (DIR* d = ::opendir(root.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name[0] != '.' && !readFile(root + "/" + name + "/expected.jsonl").empty()) scenes.push_back(name);
    }
    ::closedir(d);
  }
  std::sort(scenes.begin(), scenes.end());
  return scenes;
}

TEST(Golden, EveryFixtureWithExpectedOutputMatches) {
  const std::vector<std::string> scenes = goldenScenes();
  ASSERT_FALSE(scenes.empty()) << "no fixtures/<scene>/expected.jsonl found";
  for (const std::string& scene : scenes) {
    SCOPED_TRACE(scene);
    const std::string dir = sourceDir() + "/fixtures/" + scene;
    const CommandResult r = runCuboid("detect --no-progress " + shellQuote(dir));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string expected = withoutTimes(readFile(dir + "/expected.jsonl"));
    const std::string actual = withoutTimes(r.out);
    if (expected != actual) {
      // Show the first differing line rather than two whole files.
      std::size_t i = 0;
      while (i < expected.size() && i < actual.size() && expected[i] == actual[i]) ++i;
      const std::size_t from = expected.rfind('\n', i) == std::string::npos ? 0 : expected.rfind('\n', i) + 1;
      ADD_FAILURE() << "output differs from " << dir << "/expected.jsonl (regenerate with "
                    << "scripts/update-golden.sh if the change is intended)\nexpected: "
                    << expected.substr(from, expected.find('\n', from) - from)
                    << "\nactual:   " << actual.substr(from, actual.find('\n', from) - from);
    }
  }
}

TEST(Golden, SampleMeetsTheAccuracyTargets) {
  const std::string dir = sourceDir() + "/fixtures/sample";
  const CommandResult r = runCuboid("eval --require-precision 0.995 --require-recall 0.95 " + shellQuote(dir));
  EXPECT_EQ(r.exitCode, 0) << r.out << r.err;
}

}  // namespace
}  // namespace cuboid::test
