// SPDX-License-Identifier: MIT
// Arena: one block reserved at start-up, handed out by bumping a pointer, reset per frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <type_traits>

#include "cuboid/span.h"

namespace cuboid {

/// A bump allocator over a single block. reserve() is the only call that touches the heap;
/// allocate() hands out 64-byte-aligned pieces and returns an empty span when the block is
/// exhausted (the caller counts that, see FrameStats); reset() makes the whole block free
/// again without touching the heap. Objects placed here must be trivially destructible.
class Arena {
public:
  static constexpr std::size_t kAlignment = 64;

  Arena() = default;
  explicit Arena(std::size_t bytes) { reserve(bytes); }
  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;
  Arena(Arena&&) noexcept = default;
  Arena& operator=(Arena&&) noexcept = default;

  /// Allocates the block (set-up only). Any earlier allocations become invalid.
  void reserve(std::size_t bytes);

  /// `count` value-uninitialised elements, or an empty span if they do not fit.
  template <typename T>
  Span<T> allocate(std::size_t count) {
    static_assert(std::is_trivially_destructible_v<T>, "arena holds plain data only");
    static_assert(alignof(T) <= kAlignment, "over-aligned type");
    if (count > static_cast<std::size_t>(-1) / sizeof(T)) {
      ++failures_;
      return Span<T>();
    }
    void* p = allocateBytes(count * sizeof(T));
    if (p == nullptr) return Span<T>();
    return Span<T>(static_cast<T*>(p), count);
  }

  /// Frees everything handed out since the last reset (no heap traffic).
  void reset() { used_ = 0; }

  std::size_t capacity() const { return capacity_; }
  std::size_t used() const { return used_; }
  /// The most bytes ever in use at once: how to size the arena from a real run.
  std::size_t highWater() const { return highWater_; }
  /// How many allocate() calls did not fit since reserve().
  std::size_t failures() const { return failures_; }

private:
  void* allocateBytes(std::size_t bytes);

  std::unique_ptr<unsigned char[]> block_;
  unsigned char* base_ = nullptr;  // block_ rounded up to kAlignment
  std::size_t capacity_ = 0;
  std::size_t used_ = 0;
  std::size_t highWater_ = 0;
  std::size_t failures_ = 0;
};

}  // namespace cuboid
