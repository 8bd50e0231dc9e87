// SPDX-License-Identifier: MIT
// Arena: aligned bump allocation, exhaustion reported, reset without heap.
#include "core/arena.h"

#include <gtest/gtest.h>

#include <cstdint>

#include "alloc_guard.h"

namespace cuboid {
namespace {

TEST(Arena, AllocationsAreAlignedAndDisjoint) {
  Arena arena(1024);
  Span<std::uint8_t> a = arena.allocate<std::uint8_t>(3);
  Span<double> b = arena.allocate<double>(5);
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 5u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(a.data()) % Arena::kAlignment, 0u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b.data()) % Arena::kAlignment, 0u);
  EXPECT_GE(reinterpret_cast<const unsigned char*>(b.data()), a.data() + 3);
}

TEST(Arena, ExhaustionReturnsEmptyAndCounts) {
  Arena arena(128);
  EXPECT_EQ(arena.allocate<char>(128).size(), 128u);
  EXPECT_TRUE(arena.allocate<char>(1).empty());
  EXPECT_EQ(arena.failures(), 1u);
  // A size whose byte count overflows must fail, not wrap.
  EXPECT_TRUE(arena.allocate<double>(static_cast<std::size_t>(-1) / 4).empty());
  EXPECT_EQ(arena.failures(), 2u);
}

TEST(Arena, ResetReusesTheBlockWithoutHeap) {
  Arena arena(4096);
  const std::size_t n = test::countAllocations([&] {
    for (int i = 0; i < 50; ++i) {
      arena.reset();
      ASSERT_EQ(arena.allocate<float>(512).size(), 512u);
      ASSERT_EQ(arena.allocate<float>(500).size(), 500u);
    }
  });
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(arena.highWater(), 2048u + 2048u);
}

}  // namespace
}  // namespace cuboid
