// SPDX-License-Identifier: MIT
// FixedVector<T>: a vector whose capacity is fixed when it is set up; push reports failure.
#pragma once

#include <algorithm>
#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>

#include "cuboid/span.h"

namespace cuboid {

/// Capacity is chosen once, by the constructor or init(), which are the only places that
/// allocate. push() returns false when full and leaves the vector unchanged, so a caller
/// counts the overflow instead of crashing. T must be trivially destructible (the frame
/// loop only ever clear()s).
template <typename T>
class FixedVector {
  static_assert(std::is_trivially_destructible_v<T>, "FixedVector holds plain data only");

public:
  FixedVector() = default;
  explicit FixedVector(std::size_t capacity) { init(capacity); }
  FixedVector(FixedVector&&) noexcept = default;
  FixedVector& operator=(FixedVector&&) noexcept = default;
  FixedVector(const FixedVector&) = delete;
  FixedVector& operator=(const FixedVector&) = delete;

  /// (Re)allocates storage for `capacity` elements and empties the vector. Set-up only.
  void init(std::size_t capacity) {
    storage_.reset(capacity ? new T[capacity]() : nullptr);
    capacity_ = capacity;
    size_ = 0;
  }

  bool push(const T& value) {
    if (size_ == capacity_) return false;
    storage_[size_++] = value;
    return true;
  }
  /// Appends a value-initialised element and returns it, or nullptr when full.
  T* emplace() {
    if (size_ == capacity_) return nullptr;
    storage_[size_] = T{};
    return &storage_[size_++];
  }
  /// Sets the size to `n` (false, and no change, beyond the capacity). Elements past the
  /// old size keep whatever they held: hot loops size the vector once and then write its
  /// elements through data(), which spares the per-element capacity check of push().
  bool resize(std::size_t n) {
    if (n > capacity_) return false;
    size_ = n;
    return true;
  }
  /// `n` copies of `value` (false, and no change, beyond the capacity).
  bool assign(std::size_t n, const T& value) {
    if (n > capacity_) return false;
    std::fill(storage_.get(), storage_.get() + n, value);
    size_ = n;
    return true;
  }
  void popBack() {
    if (size_ > 0) --size_;
  }
  void clear() { size_ = 0; }
  /// Shrinks to `n` elements (no effect when n >= size()).
  void truncate(std::size_t n) {
    if (n < size_) size_ = n;
  }

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == capacity_; }

  T& operator[](std::size_t i) { return storage_[i]; }
  const T& operator[](std::size_t i) const { return storage_[i]; }
  T& back() { return storage_[size_ - 1]; }
  const T& back() const { return storage_[size_ - 1]; }
  T* data() { return storage_.get(); }
  const T* data() const { return storage_.get(); }
  T* begin() { return storage_.get(); }
  T* end() { return storage_.get() + size_; }
  const T* begin() const { return storage_.get(); }
  const T* end() const { return storage_.get() + size_; }

  Span<T> span() { return Span<T>(storage_.get(), size_); }
  Span<const T> span() const { return Span<const T>(storage_.get(), size_); }

private:
  std::unique_ptr<T[]> storage_;
  std::size_t capacity_ = 0;
  std::size_t size_ = 0;
};

}  // namespace cuboid
