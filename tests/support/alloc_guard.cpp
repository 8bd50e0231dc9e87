// SPDX-License-Identifier: MIT
// Counting replacements of the global allocation functions, for the no-allocation tests.
#include "alloc_guard.h"

#include <Eigen/Core>
#include <cstdlib>
#include <new>

// Sanitizers interpose malloc themselves; replacing it too would break their bookkeeping,
// so under ASan/TSan/MSan only operator new is counted.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define CUBOID_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || __has_feature(thread_sanitizer)
#define CUBOID_COUNT_MALLOC 0
#endif
#endif
#ifndef CUBOID_COUNT_MALLOC
#define CUBOID_COUNT_MALLOC 1
#endif

namespace {

// Initial-exec TLS in the executable: reading it never allocates.
thread_local int tlsGuards = 0;
thread_local std::size_t tlsCount = 0;

inline void noteAllocation() {
  if (tlsGuards > 0) ++tlsCount;
}

}  // namespace

namespace cuboid::test {

AllocGuard::AllocGuard() : start_(tlsCount) {
  if (tlsGuards++ == 0) Eigen::internal::set_is_malloc_allowed(false);
}

AllocGuard::~AllocGuard() {
  if (--tlsGuards == 0) Eigen::internal::set_is_malloc_allowed(true);
}

std::size_t AllocGuard::count() const { return tlsCount - start_; }

bool AllocGuard::mallocCounted() { return CUBOID_COUNT_MALLOC != 0; }

}  // namespace cuboid::test

#if CUBOID_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t size) {
  noteAllocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  noteAllocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  noteAllocation();
  return __libc_realloc(p, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  noteAllocation();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  noteAllocation();
  return __libc_memalign(alignment, size);
}
}
#endif

// operator new in all its forms. Each allocation is counted once: by malloc when the C
// functions are counted, else here.
namespace {

void* countedNew(std::size_t size) {
#if !CUBOID_COUNT_MALLOC
  noteAllocation();
#endif
  void* p = std::malloc(size ? size : 1);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

void* countedAlignedNew(std::size_t size, std::align_val_t align) {
#if !CUBOID_COUNT_MALLOC
  noteAllocation();
#endif
  void* p = nullptr;
  const auto a = static_cast<std::size_t>(align) < sizeof(void*) ? sizeof(void*) : static_cast<std::size_t>(align);
  if (posix_memalign(&p, a, size ? size : 1) != 0) throw std::bad_alloc();
  return p;
}

}  // namespace

void* operator new(std::size_t size) { return countedNew(size); }
void* operator new[](std::size_t size) { return countedNew(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return countedNew(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return countedNew(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t a) { return countedAlignedNew(size, a); }
void* operator new[](std::size_t size, std::align_val_t a) { return countedAlignedNew(size, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
