// SPDX-License-Identifier: MIT
// The allocation guard itself: it must see allocations, or every no-alloc test is void.
#include "alloc_guard.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

namespace cuboid::test {
namespace {

TEST(AllocGuard, CountsOperatorNew) {
  const std::size_t n = countAllocations([] {
    auto p = std::make_unique<int>(3);
    std::vector<int> v(100);
    ASSERT_EQ(*p + v[0], 3);
  });
  EXPECT_EQ(n, 2u);
}

TEST(AllocGuard, CountsMallocWhereItCan) {
  const std::size_t n = countAllocations([] {
    void* volatile p = std::malloc(64);
    std::free(p);
  });
  EXPECT_EQ(n, AllocGuard::mallocCounted() ? 1u : 0u);
}

TEST(AllocGuard, StackWorkIsFree) {
  const std::size_t n = countAllocations([] {
    Eigen::Matrix3f m = Eigen::Matrix3f::Identity() * 2.f;
    volatile float trace = m.trace();
    (void)trace;
  });
  EXPECT_EQ(n, 0u);
}

TEST(AllocGuard, NestedGuardsBothCount) {
  AllocGuard outer;
  {
    AllocGuard inner;
    std::string s(200, 'x');
    EXPECT_EQ(inner.count(), 1u);
  }
  EXPECT_EQ(outer.count(), 1u);
}

}  // namespace
}  // namespace cuboid::test
