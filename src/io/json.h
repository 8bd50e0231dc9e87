// SPDX-License-Identifier: MIT
// A small JSON reader (RFC 8259) with positions in errors and hard limits, plus writing helpers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "cuboid/span.h"
#include "cuboid/status.h"

namespace cuboid::io::json {

/// The kind of a JSON value.
enum class Type : std::uint8_t { Null, Bool, Number, String, Array, Object };

/// Lower-case name of a type, as used in error messages ("number", "object", ...).
const char* typeName(Type t);

/// One parsed JSON value (a small DOM). Parsing allocates; it is a set-up and tool-side
/// facility, never used in the frame loop. Object members keep file order; duplicate keys
/// are rejected by the parser, so lookups are unambiguous.
struct Value {
  Type type = Type::Null;
  bool boolean = false;    ///< when type == Bool
  double number = 0;       ///< when type == Number (always finite)
  std::string string;      ///< when type == String (UTF-8, escapes resolved)
  std::vector<Value> items;                             ///< when type == Array
  std::vector<std::pair<std::string, Value>> members;   ///< when type == Object, file order
  int line = 0;    ///< 1-based line where the value starts (offset by ParseOptions::firstLine)
  int column = 0;  ///< 1-based byte column where the value starts

  /// The member named `key`, or nullptr (also when this is not an object).
  const Value* find(const char* key) const;
};

/// Limits that bound what a parse can consume. Exceeding one is Errc::OutOfRange.
struct ParseOptions {
  std::size_t maxBytes = std::size_t{4} << 20;   ///< whole input
  int maxDepth = 32;                              ///< nesting of arrays/objects
  std::size_t maxStringBytes = 64 * 1024;         ///< one string, after unescaping
  /// Values in the whole document. A Value is ~100 bytes, so this bounds the DOM at ~13 MB
  /// whatever the input ("[0,0,0,...]" would otherwise cost 50x its size).
  std::size_t maxValues = std::size_t{1} << 17;
  int firstLine = 1;  ///< line number of the first byte (for JSON Lines: the file's line)
};

/// Parses exactly one JSON value surrounded by optional whitespace. Errors are
/// "line L, column C: <what>" (InvalidArgument for syntax, Truncated when the input ends
/// inside a value, OutOfRange for limits and numbers beyond double range).
Result<Value> parse(ByteSpan text, const ParseOptions& options = {});

/// A value together with its key path, for lookups whose errors name the path, e.g.
/// `missing key "depth.fx"` or `line 3, column 9: "depth.fx" must be a number, not a string`.
/// A Ref to a missing member is valid and reports "missing key" when read. It points into
/// the Value it came from, which must outlive it. Copying is cheap (path is inline).
class Ref {
public:
  static constexpr std::size_t kMaxPath = 128;

  Ref() = default;
  /// The root of a document; `name` (may be "") prefixes paths, e.g. "" gives "depth.fx".
  explicit Ref(const Value& root, const char* name = "");

  bool exists() const { return value_ != nullptr; }
  const Value* value() const { return value_; }
  const char* path() const { return path_; }

  /// Member `key` (path "a.key"); a missing key or a non-object gives a Ref that does not exist
  /// (reading it reports the problem).
  Ref operator[](const char* key) const;
  /// Array element i (path "a[i]").
  Ref at(std::size_t i) const;
  /// Number of array elements (0 if not an array).
  std::size_t size() const;

  /// Typed reads. Each returns InvalidArgument/NotFound naming path and position.
  Status requireType(Type t) const;
  Status get(double* out) const;       ///< a number
  Status get(float* out) const;        ///< a number that fits a float's range
  Status get(bool* out) const;         ///< true/false
  Status get(std::string* out) const;  ///< a string
  /// An integer number in [minValue, maxValue] ("must be an integer in 1..32768").
  Status getInt(std::int64_t* out, std::int64_t minValue, std::int64_t maxValue) const;
  /// An array of exactly n numbers ("must be an array of 9 numbers, got 8").
  Status getNumbers(double* out, std::size_t n) const;
  /// Like get(), but leaves *out unchanged and returns ok when the key is absent.
  template <typename T>
  Status getOptional(T* out) const {
    return exists() ? get(out) : Status::ok();
  }

  /// Error helper: "line L, column C: \"<path>\" <message>" (or without position if missing).
  Status error(Errc code, const char* fmt, ...) const __attribute__((format(printf, 3, 4)));

private:
  const Value* value_ = nullptr;
  const Value* parent_ = nullptr;  // for the position of a missing member
  char path_[kMaxPath] = {};
};

// ---- Writing ----------------------------------------------------------------------------

/// Longest text formatNumber() writes (a shortest round-trip double, or "null").
constexpr std::size_t kMaxNumberChars = 32;

/// Writes `v` with the fewest significant digits (1..17) that parse back to exactly the same
/// double, without the locale (std::to_chars); without an exponent for decimal exponents
/// -5 < e < 17, e.g. 0.001 -> "0.001", 423.5 -> "423.5", 640 -> "640", 10 -> "10",
/// 0.0003 -> "0.0003", 1e-7 -> "1e-07", 1e20 -> "1e+20", -0.0 -> "-0".
/// Non-finite values are written as "null" (JSON has no NaN). Returns the length (no NUL),
/// or 0 if `size` is too small. Does not allocate.
std::size_t formatNumber(char* buf, std::size_t size, double v);

/// Writes `v` with exactly `decimals` digits after the point ("%.<decimals>f" without the
/// locale); -0 is written as 0 so outputs compare equal. "null" for non-finite.
/// Returns the length, or 0 if it does not fit. Does not allocate.
std::size_t formatFixed(char* buf, std::size_t size, double v, int decimals);

/// Appends formatNumber(v) to `out`.
void appendNumber(std::string& out, double v);
/// Appends `s` as a JSON string literal with quotes and escapes.
void appendString(std::string& out, const char* s);
/// Writes `s` as a JSON string literal into buf; returns the length, 0 if it does not fit.
std::size_t formatString(char* buf, std::size_t size, const char* s);

}  // namespace cuboid::io::json
