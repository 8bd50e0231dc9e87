// SPDX-License-Identifier: MIT
// Small helpers shared by the io tests: bytes from strings, message matching.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "cuboid/span.h"
#include "cuboid/status.h"

namespace cuboid::test {

inline ByteSpan bytesOf(const std::string& s) {
  return ByteSpan(reinterpret_cast<const unsigned char*>(s.data()), s.size());
}

/// Asserts that `status` is an error whose message contains every one of `parts`.
#define EXPECT_ERROR_HAS(status, ...)                                                       \
  do {                                                                                      \
    const ::cuboid::Status s_ = (status);                                                   \
    EXPECT_FALSE(s_.isOk()) << "expected an error";                                         \
    for (const char* part_ : {__VA_ARGS__})                                                 \
      EXPECT_NE(std::string(s_.message()).find(part_), std::string::npos)                   \
          << "message \"" << s_.message() << "\" lacks \"" << part_ << "\"";                \
  } while (false)

}  // namespace cuboid::test
