// SPDX-License-Identifier: MIT
// Status and Result<T>: the error type of every boundary (files, config, devices).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>

namespace cuboid {

/// What kind of failure a Status carries. `Ok` means success.
enum class Errc : std::uint8_t {
  Ok = 0,
  InvalidArgument,  ///< input is malformed or a value is out of its valid range
  Truncated,        ///< input ends before the data it announces
  OutOfRange,       ///< a number or size exceeds what can be represented or allocated
  Io,               ///< the OS reported an I/O failure
  Timeout,          ///< nothing arrived within the allowed time
  DeviceLost,       ///< the device went away (ENODEV, EIO mid-stream)
  Unsupported,      ///< a valid request this build or device cannot serve
  NotFound,         ///< a file, key, device or frame does not exist
  Busy,             ///< the resource is in use
};

/// Short lower-case name of an error code, e.g. "truncated".
const char* errcName(Errc code);

/// Success, or an error code with a message that names what is wrong, e.g.
/// `camera.json: missing key "depth.fx"`. The message lives inline (no heap), so a
/// Status can be made and passed anywhere, including the frame loop. Messages longer
/// than kMaxMessage-1 bytes are cut.
class [[nodiscard]] Status {
public:
  static constexpr std::size_t kMaxMessage = 256;

  /// Success.
  Status() = default;
  static Status ok() { return Status(); }
  /// An error with a printf-style message. `code` must not be Errc::Ok.
  static Status error(Errc code, const char* fmt, ...) __attribute__((format(printf, 2, 3)));

  bool isOk() const { return code_ == Errc::Ok; }
  Errc code() const { return code_; }
  /// The message; "" for success.
  const char* message() const { return message_; }

  /// Prepends context to the message: `withContext("%s", path)` turns
  /// "line 3: bad" into "<path>: line 3: bad". No effect on success.
  Status& withContext(const char* fmt, ...) __attribute__((format(printf, 2, 3)));

private:
  Errc code_ = Errc::Ok;
  char message_[kMaxMessage] = {};
};

/// A value of type T, or the Status that says why there is none.
template <typename T>
class [[nodiscard]] Result {
public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  Result(Status status) : status_(std::move(status)) {}  // NOLINT: implicit by design

  bool isOk() const { return value_.has_value(); }
  const Status& status() const { return status_; }
  /// The value. Only valid when isOk().
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }

private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace cuboid

/// Returns the Status of `expr` from the enclosing function when it is an error.
#define CUBOID_TRY(expr)                                     \
  do {                                                       \
    ::cuboid::Status cuboid_try_status_ = (expr);            \
    if (!cuboid_try_status_.isOk()) return cuboid_try_status_; \
  } while (false)
