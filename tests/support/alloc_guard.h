// SPDX-License-Identifier: MIT
// AllocGuard: counts heap allocations made by this thread while it is alive.
#pragma once

#include <cstddef>

namespace cuboid::test {

/// While an AllocGuard lives, every global operator new (all forms) made by this thread is
/// counted, and Eigen's runtime no-malloc switch is off (Eigen asserts in builds with
/// assertions). malloc/calloc/realloc/posix_memalign/aligned_alloc are counted too, except
/// under sanitizers, which own those symbols (mallocCounted() says which). Guards nest.
class AllocGuard {
public:
  AllocGuard();
  ~AllocGuard();
  AllocGuard(const AllocGuard&) = delete;
  AllocGuard& operator=(const AllocGuard&) = delete;

  /// Allocations counted since this guard was made.
  std::size_t count() const;
  /// True when the C allocation functions are counted as well as operator new.
  static bool mallocCounted();

private:
  std::size_t start_;
};

/// Runs f() under an AllocGuard and returns how many allocations it made.
template <typename F>
std::size_t countAllocations(F&& f) {
  AllocGuard guard;
  f();
  return guard.count();
}

}  // namespace cuboid::test
