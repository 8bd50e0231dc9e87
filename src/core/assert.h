// SPDX-License-Identifier: MIT
// CUBOID_ASSERT: for internal invariants only, never for checking input.
#pragma once

#include <cstdio>
#include <cstdlib>

#ifdef NDEBUG
#define CUBOID_ASSERT(cond) ((void)0)
#else
#define CUBOID_ASSERT(cond)                                                               \
  ((cond) ? (void)0                                                                       \
          : (std::fprintf(stderr, "%s:%d: internal error: %s\n", __FILE__, __LINE__, #cond), \
             std::abort()))
#endif
