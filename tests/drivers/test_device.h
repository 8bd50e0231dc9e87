// SPDX-License-Identifier: MIT
// Shared helper of the driver tests: a FakeSys loaded from fixtures/devices/d435.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "fake_sys.h"
#include "test_paths.h"

namespace cuboid::test {

inline std::string deviceFixtureDir() { return sourceDir() + "/fixtures/devices/d435"; }

inline std::unique_ptr<fake::FakeSys> makeFakeD435() {
  auto sys = std::make_unique<fake::FakeSys>();
  const Status s = sys->loadDirectory(deviceFixtureDir());
  EXPECT_TRUE(s.isOk()) << s.message();
  return sys;
}

}  // namespace cuboid::test
