// SPDX-License-Identifier: MIT
// FixedVector: fixed capacity, push reports failure.
#include "core/fixed_vector.h"

#include <gtest/gtest.h>

#include "alloc_guard.h"

namespace cuboid {
namespace {

TEST(FixedVector, PushFailsExactlyAtCapacity) {
  FixedVector<int> v(3);
  EXPECT_TRUE(v.push(1));
  EXPECT_TRUE(v.push(2));
  EXPECT_TRUE(v.push(3));
  EXPECT_TRUE(v.full());
  EXPECT_FALSE(v.push(4));
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[2], 3);
}

TEST(FixedVector, ZeroCapacityRejectsEverything) {
  FixedVector<int> v(0);
  EXPECT_FALSE(v.push(1));
  EXPECT_EQ(v.emplace(), nullptr);
  EXPECT_TRUE(v.empty());
}

TEST(FixedVector, ClearAndReuseDoNotAllocate) {
  FixedVector<double> v(100);
  const std::size_t n = test::countAllocations([&] {
    for (int round = 0; round < 10; ++round) {
      v.clear();
      for (int i = 0; i < 100; ++i) ASSERT_TRUE(v.push(i));
      ASSERT_FALSE(v.push(0));
    }
  });
  EXPECT_EQ(n, 0u);
}

// resize() and assign() stop at the capacity exactly as push() does, without touching the
// vector when refused; resize keeps the elements it already held, and neither allocates.
TEST(FixedVector, ResizeAndAssignStopAtCapacity) {
  FixedVector<int> v(4);
  const std::size_t n = test::countAllocations([&] {
    ASSERT_TRUE(v.assign(3, 7));
    ASSERT_EQ(v.size(), 3u);
    EXPECT_EQ(v[0], 7);
    EXPECT_EQ(v[2], 7);
    v[1] = 5;
    EXPECT_TRUE(v.resize(1));
    EXPECT_TRUE(v.resize(3));
    EXPECT_EQ(v[1], 5) << "resize keeps what the storage held";
    EXPECT_FALSE(v.resize(5));
    EXPECT_FALSE(v.assign(5, 1));
    EXPECT_EQ(v.size(), 3u);
    EXPECT_EQ(v[0], 7);
    EXPECT_TRUE(v.resize(4));
    EXPECT_TRUE(v.full());
    EXPECT_FALSE(v.push(1));
    EXPECT_TRUE(v.assign(0, 1));
    EXPECT_TRUE(v.empty());
  });
  EXPECT_EQ(n, 0u);
}

TEST(FixedVector, EmplaceValueInitialises) {
  struct P {
    int a;
    float b;
  };
  FixedVector<P> v(2);
  v.push(P{7, 1.f});
  v.clear();
  P* p = v.emplace();
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->a, 0);
  EXPECT_EQ(p->b, 0.f);
}

TEST(FixedVector, TruncateAndPop) {
  FixedVector<int> v(5);
  for (int i = 0; i < 5; ++i) v.push(i);
  v.truncate(2);
  EXPECT_EQ(v.size(), 2u);
  v.truncate(4);
  EXPECT_EQ(v.size(), 2u);
  v.popBack();
  v.popBack();
  v.popBack();
  EXPECT_TRUE(v.empty());
}

}  // namespace
}  // namespace cuboid
