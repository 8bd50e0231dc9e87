// SPDX-License-Identifier: MIT
// Status: inline, fixed-size error messages (no heap, safe in the frame loop).
#include "cuboid/status.h"

#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace cuboid {

const char* errcName(Errc code) {
  switch (code) {
    case Errc::Ok: return "ok";
    case Errc::InvalidArgument: return "invalid argument";
    case Errc::Truncated: return "truncated";
    case Errc::OutOfRange: return "out of range";
    case Errc::Io: return "i/o error";
    case Errc::Timeout: return "timeout";
    case Errc::DeviceLost: return "device lost";
    case Errc::Unsupported: return "unsupported";
    case Errc::NotFound: return "not found";
    case Errc::Busy: return "busy";
  }
  return "unknown";
}

Status Status::error(Errc code, const char* fmt, ...) {
  Status s;
  // An error must never read as success, whatever the caller passed.
  s.code_ = code == Errc::Ok ? Errc::InvalidArgument : code;
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(s.message_, kMaxMessage, fmt, args);
  va_end(args);
  return s;
}

Status& Status::withContext(const char* fmt, ...) {
  if (isOk()) return *this;
  char prefix[kMaxMessage];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(prefix, sizeof prefix, fmt, args);
  va_end(args);
  // Join as prefix + ": " + message, cut to the buffer (no snprintf: the cut is the point).
  char joined[kMaxMessage];
  std::size_t n = 0;
  for (const char* part : {static_cast<const char*>(prefix), ": ", static_cast<const char*>(message_)}) {
    for (const char* c = part; *c != '\0' && n + 1 < kMaxMessage; ++c) joined[n++] = *c;
  }
  joined[n] = '\0';
  std::memcpy(message_, joined, n + 1);
  return *this;
}

}  // namespace cuboid
