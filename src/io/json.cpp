// SPDX-License-Identifier: MIT
// JSON reader (recursive descent, bounded) and locale-free number/string writers.
#include "io/json.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <limits>

// Design notes:
// - The reader builds a small DOM (Value). Config, camera.json and JSON Lines files are read
//   at set-up or by tools, so allocation here is fine; the frame loop never parses JSON.
// - Every limit (bytes, depth, string length, value count) is checked as it is reached, so a
//   hostile or corrupt file costs bounded time, stack and memory and yields an error with a
//   position instead of a crash.
// - Numbers are read with std::from_chars and written with std::to_chars: both are exact and
//   ignore the C locale (strtod would read "0,5" under a German locale), which keeps x86-64
//   and aarch64 outputs bit-identical.
// - Positions are 1-based line and byte column, the convention of compilers and editors.

namespace cuboid::io::json {

const char* typeName(Type t) {
  switch (t) {
    case Type::Null: return "null";
    case Type::Bool: return "boolean";
    case Type::Number: return "number";
    case Type::String: return "string";
    case Type::Array: return "array";
    case Type::Object: return "object";
  }
  return "unknown";
}

const Value* Value::find(const char* key) const {
  // Linear search: our objects have a handful of members, and a vector keeps file order
  // (a map would not) at no hashing cost.
  if (type != Type::Object) return nullptr;
  for (const auto& m : members) {
    if (m.first == key) return &m.second;
  }
  return nullptr;
}

namespace {

// The parser walks the bytes once, tracking line and column for every error. It never
// reads past `end_`, and every loop consumes at least one byte, so any input terminates.
class Parser {
public:
  Parser(ByteSpan text, const ParseOptions& options)
      : p_(text.data()), begin_(text.data()), end_(text.data() + text.size()), options_(options),
        line_(options.firstLine) {}

  // A document is one value with optional whitespace around it (RFC 8259 section 2);
  // anything after it is an error, so "{}x" is not silently accepted.
  Status parseDocument(Value* out) {
    skipSpace();
    CUBOID_TRY(parseValue(out, 0));
    skipSpace();
    if (p_ != end_) return fail(Errc::InvalidArgument, "unexpected '%s' after the value", describeHere());
    return Status::ok();
  }

private:
  // Column is 1-based and counts bytes since the last newline.
  int column() const { return static_cast<int>(p_ - lineStart_) + 1; }

  // Every syntax error goes through here so that each carries "line L, column C".
  Status fail(Errc code, const char* fmt, ...) __attribute__((format(printf, 3, 4))) {
    char what[Status::kMaxMessage];
    va_list args;
    va_start(args, fmt);
    std::vsnprintf(what, sizeof what, fmt, args);
    va_end(args);
    return Status::error(code, "line %d, column %d: %s", line_, column(), what);
  }

  // A printable description of the byte at p_ for error messages. Non-printable bytes are
  // shown as \xNN so a message never carries raw control characters to a terminal.
  const char* describeHere() {
    if (p_ == end_) return "end of input";
    const unsigned char c = *p_;
    if (c >= 0x20 && c < 0x7f) {
      here_[0] = static_cast<char>(c);
      here_[1] = '\0';
    } else {
      std::snprintf(here_, sizeof here_, "\\x%02x", c);
    }
    return here_;
  }

  // The four whitespace bytes of RFC 8259 section 2; newlines advance the line counter.
  void skipSpace() {
    while (p_ != end_) {
      const unsigned char c = *p_;
      if (c == '\n') {
        ++line_;
        ++p_;
        lineStart_ = p_;
      } else if (c == ' ' || c == '\t' || c == '\r') {
        ++p_;
      } else {
        break;
      }
    }
  }

  // true, false, null: the whole word must match; a prefix at the end of input is Truncated.
  Status expectLiteral(const char* word) {
    for (const char* w = word; *w != '\0'; ++w, ++p_) {
      if (p_ == end_) return fail(Errc::Truncated, "input ends inside '%s'", word);
      if (*p_ != static_cast<unsigned char>(*w)) return fail(Errc::InvalidArgument, "invalid literal (expected '%s')", word);
    }
    return Status::ok();
  }

  // Dispatches on the first byte of a value. `depth` counts enclosing arrays/objects; the
  // recursion is bounded by options_.maxDepth, so deep nesting cannot overflow the stack.
  Status parseValue(Value* out, int depth) {
    if (++values_ > options_.maxValues)
      return fail(Errc::OutOfRange, "more than %zu values", options_.maxValues);
    out->line = line_;
    out->column = column();
    if (p_ == end_) return fail(Errc::Truncated, "input ends where a value was expected");
    switch (*p_) {
      case '{': return parseObject(out, depth + 1);
      case '[': return parseArray(out, depth + 1);
      case '"':
        out->type = Type::String;
        return parseString(&out->string);
      case 't':
        out->type = Type::Bool;
        out->boolean = true;
        return expectLiteral("true");
      case 'f':
        out->type = Type::Bool;
        out->boolean = false;
        return expectLiteral("false");
      case 'n':
        out->type = Type::Null;
        return expectLiteral("null");
      default:
        if (*p_ == '-' || (*p_ >= '0' && *p_ <= '9')) {
          out->type = Type::Number;
          return parseNumber(&out->number);
        }
        return fail(Errc::InvalidArgument, "unexpected '%s' where a value was expected", describeHere());
    }
  }

  // object = '{' [ member *( ',' member ) ] '}', member = string ':' value (RFC 8259 s4).
  // Trailing commas are rejected, as the grammar demands.
  Status parseObject(Value* out, int depth) {
    if (depth > options_.maxDepth) return fail(Errc::OutOfRange, "nesting deeper than %d", options_.maxDepth);
    out->type = Type::Object;
    ++p_;  // '{'
    skipSpace();
    if (p_ != end_ && *p_ == '}') {
      ++p_;
      return Status::ok();
    }
    for (;;) {
      skipSpace();
      if (p_ == end_) return fail(Errc::Truncated, "input ends inside an object");
      if (*p_ != '"') return fail(Errc::InvalidArgument, "expected a string key, got '%s'", describeHere());
      const int keyLine = line_, keyColumn = column();
      std::string key;
      CUBOID_TRY(parseString(&key));
      // Duplicate keys make "which one wins" ambiguous; RFC 8259 leaves it open, we reject.
      if (out->find(key.c_str()) != nullptr)
        return Status::error(Errc::InvalidArgument, "line %d, column %d: duplicate key \"%s\"", keyLine, keyColumn,
                             key.c_str());
      skipSpace();
      if (p_ == end_) return fail(Errc::Truncated, "input ends inside an object");
      if (*p_ != ':') return fail(Errc::InvalidArgument, "expected ':' after key \"%s\", got '%s'", key.c_str(), describeHere());
      ++p_;
      skipSpace();
      out->members.emplace_back(std::move(key), Value{});
      CUBOID_TRY(parseValue(&out->members.back().second, depth));
      skipSpace();
      if (p_ == end_) return fail(Errc::Truncated, "input ends inside an object");
      if (*p_ == ',') {
        ++p_;
        continue;
      }
      if (*p_ == '}') {
        ++p_;
        return Status::ok();
      }
      return fail(Errc::InvalidArgument, "expected ',' or '}' in an object, got '%s'", describeHere());
    }
  }

  // array = '[' [ value *( ',' value ) ] ']' (RFC 8259 section 5).
  Status parseArray(Value* out, int depth) {
    if (depth > options_.maxDepth) return fail(Errc::OutOfRange, "nesting deeper than %d", options_.maxDepth);
    out->type = Type::Array;
    ++p_;  // '['
    skipSpace();
    if (p_ != end_ && *p_ == ']') {
      ++p_;
      return Status::ok();
    }
    for (;;) {
      skipSpace();
      out->items.emplace_back();
      CUBOID_TRY(parseValue(&out->items.back(), depth));
      skipSpace();
      if (p_ == end_) return fail(Errc::Truncated, "input ends inside an array");
      if (*p_ == ',') {
        ++p_;
        continue;
      }
      if (*p_ == ']') {
        ++p_;
        return Status::ok();
      }
      return fail(Errc::InvalidArgument, "expected ',' or ']' in an array, got '%s'", describeHere());
    }
  }

  // One hex digit, or -1; both cases are accepted, as RFC 8259 section 7 allows.
  static int hexValue(unsigned char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  }

  // The four hex digits after "\\u" (a UTF-16 code unit).
  Status parseHex4(std::uint32_t* out) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i, ++p_) {
      if (p_ == end_) return fail(Errc::Truncated, "input ends inside a \\u escape");
      const int h = hexValue(*p_);
      if (h < 0) return fail(Errc::InvalidArgument, "invalid hex digit '%s' in a \\u escape", describeHere());
      v = v * 16 + static_cast<std::uint32_t>(h);
    }
    *out = v;
    return Status::ok();
  }

  // Encodes one code point (at most U+10FFFF after surrogate decoding) as UTF-8.
  static void appendUtf8(std::string* s, std::uint32_t cp) {
    if (cp < 0x80) {
      s->push_back(static_cast<char>(cp));
    } else if (cp < 0x800) {
      s->push_back(static_cast<char>(0xC0 | (cp >> 6)));
      s->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    } else if (cp < 0x10000) {
      s->push_back(static_cast<char>(0xE0 | (cp >> 12)));
      s->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
      s->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    } else {
      s->push_back(static_cast<char>(0xF0 | (cp >> 18)));
      s->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
      s->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
      s->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    }
  }

  // string = '"' *char '"' with the escapes of RFC 8259 section 7. Raw bytes >= 0x80 are
  // copied through (we do not validate UTF-8: names and keys are compared as bytes).
  Status parseString(std::string* out) {
    ++p_;  // opening quote
    for (;;) {
      if (p_ == end_) return fail(Errc::Truncated, "input ends inside a string");
      if (out->size() > options_.maxStringBytes)
        return fail(Errc::OutOfRange, "string longer than %zu bytes", options_.maxStringBytes);
      const unsigned char c = *p_;
      if (c == '"') {
        ++p_;
        return Status::ok();
      }
      if (c < 0x20) return fail(Errc::InvalidArgument, "control character \\x%02x in a string", c);
      if (c != '\\') {
        out->push_back(static_cast<char>(c));
        ++p_;
        continue;
      }
      ++p_;
      if (p_ == end_) return fail(Errc::Truncated, "input ends inside an escape");
      const unsigned char e = *p_;
      switch (e) {
        case '"': out->push_back('"'); break;
        case '\\': out->push_back('\\'); break;
        case '/': out->push_back('/'); break;
        case 'b': out->push_back('\b'); break;
        case 'f': out->push_back('\f'); break;
        case 'n': out->push_back('\n'); break;
        case 'r': out->push_back('\r'); break;
        case 't': out->push_back('\t'); break;
        case 'u': {
          ++p_;
          std::uint32_t cp = 0;
          CUBOID_TRY(parseHex4(&cp));
          // UTF-16 surrogate pairs encode code points above U+FFFF (RFC 8259 section 7).
          if (cp >= 0xD800 && cp <= 0xDBFF) {
            if (end_ - p_ < 2 || p_[0] != '\\' || p_[1] != 'u')
              return fail(Errc::InvalidArgument, "high surrogate \\u%04X without its low half", cp);
            p_ += 2;
            std::uint32_t lo = 0;
            CUBOID_TRY(parseHex4(&lo));
            if (lo < 0xDC00 || lo > 0xDFFF) return fail(Errc::InvalidArgument, "invalid low surrogate \\u%04X", lo);
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
            return fail(Errc::InvalidArgument, "lone low surrogate \\u%04X", cp);
          }
          appendUtf8(out, cp);
          continue;  // p_ already past the escape
        }
        default:
          return fail(Errc::InvalidArgument, "invalid escape '\\%s'", describeHere());
      }
      ++p_;
    }
  }

  // Checks the RFC 8259 number grammar, then converts with std::from_chars, which is exact
  // (correctly rounded) and locale-independent, so every platform reads the same double.
  Status parseNumber(double* out) {
    // number = [ '-' ] int [ frac ] [ exp ]; int = '0' / digit1-9 *DIGIT (RFC 8259 s6).
    // No '+' sign, no leading zeros, no bare '.', no NaN/Infinity: JSON has none of them.
    const unsigned char* start = p_;
    if (p_ != end_ && *p_ == '-') ++p_;
    auto digits = [this]() {
      const unsigned char* s = p_;
      while (p_ != end_ && *p_ >= '0' && *p_ <= '9') ++p_;
      return p_ - s;
    };
    if (p_ == end_) return fail(Errc::Truncated, "input ends inside a number");
    if (*p_ == '0') {
      ++p_;
      if (p_ != end_ && *p_ >= '0' && *p_ <= '9') return fail(Errc::InvalidArgument, "number with a leading zero");
    } else if (digits() == 0) {
      return fail(Errc::InvalidArgument, "invalid number (no digits after '-')");
    }
    if (p_ != end_ && *p_ == '.') {
      ++p_;
      if (digits() == 0) return fail(Errc::InvalidArgument, "invalid number (no digits after '.')");
    }
    if (p_ != end_ && (*p_ == 'e' || *p_ == 'E')) {
      ++p_;
      if (p_ != end_ && (*p_ == '+' || *p_ == '-')) ++p_;
      if (digits() == 0) return fail(Errc::InvalidArgument, "invalid number (no digits in the exponent)");
    }
    // The grammar has been checked, so from_chars sees exactly one well-formed token.
    const char* first = reinterpret_cast<const char*>(start);
    const char* last = reinterpret_cast<const char*>(p_);
    double v = 0;
    const auto r = std::from_chars(first, last, v);
    if (r.ec == std::errc::result_out_of_range) {
      // from_chars reports underflow the same way; a denormal-or-zero result is harmless,
      // only overflow (|v| > DBL_MAX) is a real error.
      bool overflow = true;
      for (const char* q = first; q != last; ++q) {
        if (*q == 'e' || *q == 'E') {
          overflow = q[1] != '-';
          break;
        }
      }
      if (overflow) {
        const int len = static_cast<int>(last - first);
        p_ = start;
        return fail(Errc::OutOfRange, "number %.*s is beyond double range", len > 40 ? 40 : len, first);
      }
      v = 0;
    } else if (r.ec != std::errc() || r.ptr != last) {
      p_ = start;
      return fail(Errc::InvalidArgument, "invalid number");
    }
    *out = v;
    return Status::ok();
  }

  // Cursor and bounds of the input; p_ only moves forward and never passes end_.
  const unsigned char* p_;
  const unsigned char* begin_;
  const unsigned char* end_;
  const unsigned char* lineStart_ = begin_;
  const ParseOptions& options_;
  int line_;                // current line (options_.firstLine for the first byte)
  std::size_t values_ = 0;  // values seen so far, against options_.maxValues
  char here_[8] = {};
};

}  // namespace

// The byte limit is checked up front: it is the cheapest bound and stops a giant file
// before any allocation.
Result<Value> parse(ByteSpan text, const ParseOptions& options) {
  if (text.size() > options.maxBytes)
    return Status::error(Errc::OutOfRange, "JSON input of %zu bytes exceeds the limit of %zu", text.size(),
                         options.maxBytes);
  Value root;
  Parser parser(text, options);
  CUBOID_TRY(parser.parseDocument(&root));
  return root;
}

// ---- Ref ------------------------------------------------------------------------------

namespace {
// Appends `src` to the NUL-terminated path in dst, cutting at kMaxPath (a cut path still
// names the key well enough; printf would warn about the intended truncation).
void appendPath(char* dst, const char* src) {
  std::size_t n = std::strlen(dst);
  for (; *src != '\0' && n + 1 < Ref::kMaxPath; ++src) dst[n++] = *src;
  dst[n] = '\0';
}
void appendIndex(char* dst, std::size_t i) {
  char digits[24];
  const auto r = std::to_chars(digits, digits + sizeof digits - 1, i);
  *r.ptr = '\0';
  appendPath(dst, "[");
  appendPath(dst, digits);
  appendPath(dst, "]");
}
}  // namespace

Ref::Ref(const Value& root, const char* name) : value_(&root) { appendPath(path_, name); }

// A child of a missing value is missing too, but remembers the nearest existing ancestor
// (parent_), so "missing key" errors still point at a line.
Ref Ref::operator[](const char* key) const {
  Ref r;
  r.parent_ = value_ != nullptr ? value_ : parent_;
  r.value_ = value_ != nullptr ? value_->find(key) : nullptr;
  appendPath(r.path_, path_);
  if (path_[0] != '\0') appendPath(r.path_, ".");
  appendPath(r.path_, key);
  return r;
}

// Out-of-range indices give a missing Ref whose path shows the index ("arr[5]").
Ref Ref::at(std::size_t i) const {
  Ref r;
  r.parent_ = value_ != nullptr ? value_ : parent_;
  if (value_ != nullptr && value_->type == Type::Array && i < value_->items.size()) r.value_ = &value_->items[i];
  appendPath(r.path_, path_);
  appendIndex(r.path_, i);
  return r;
}

std::size_t Ref::size() const {
  return value_ != nullptr && value_->type == Type::Array ? value_->items.size() : 0;
}

// Position of the value itself when it exists, else of the object that lacks it.
Status Ref::error(Errc code, const char* fmt, ...) const {
  char what[Status::kMaxMessage];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(what, sizeof what, fmt, args);
  va_end(args);
  const Value* at = value_ != nullptr ? value_ : parent_;
  if (at != nullptr && at->line > 0)
    return Status::error(code, "line %d, column %d: \"%s\" %s", at->line, at->column, path_, what);
  return Status::error(code, "\"%s\" %s", path_, what);
}

Status Ref::requireType(Type t) const {
  if (value_ == nullptr) {
    // Name the key first, the way people search for it: missing key "depth.fx".
    const Value* p = parent_;
    if (p != nullptr && p->line > 0)
      return Status::error(Errc::NotFound, "line %d, column %d: missing key \"%s\"", p->line, p->column, path_);
    return Status::error(Errc::NotFound, "missing key \"%s\"", path_);
  }
  if (value_->type != t) return error(Errc::InvalidArgument, "must be a%s %s, not %s",
                                      t == Type::Array || t == Type::Object ? "n" : "", typeName(t),
                                      typeName(value_->type));
  return Status::ok();
}

Status Ref::get(double* out) const {
  CUBOID_TRY(requireType(Type::Number));
  *out = value_->number;
  return Status::ok();
}

// The configuration stores floats; a double beyond float range would silently become inf.
Status Ref::get(float* out) const {
  CUBOID_TRY(requireType(Type::Number));
  if (std::fabs(value_->number) > static_cast<double>(std::numeric_limits<float>::max()))
    return error(Errc::OutOfRange, "= %g is beyond float range", value_->number);
  *out = static_cast<float>(value_->number);
  return Status::ok();
}

Status Ref::get(bool* out) const {
  CUBOID_TRY(requireType(Type::Bool));
  *out = value_->boolean;
  return Status::ok();
}

Status Ref::get(std::string* out) const {
  CUBOID_TRY(requireType(Type::String));
  *out = value_->string;
  return Status::ok();
}

// Integers arrive as doubles (JSON has one number type); 2^53 covers every range we use.
Status Ref::getInt(std::int64_t* out, std::int64_t minValue, std::int64_t maxValue) const {
  CUBOID_TRY(requireType(Type::Number));
  const double v = value_->number;
  // Compare as doubles before converting: a cast of an out-of-range double is undefined.
  if (v != std::floor(v) || v < static_cast<double>(minValue) || v > static_cast<double>(maxValue))
    return error(Errc::OutOfRange, "= %.17g must be an integer in %lld..%lld", v, static_cast<long long>(minValue),
                 static_cast<long long>(maxValue));
  *out = static_cast<std::int64_t>(v);
  return Status::ok();
}

// Fixed-length numeric arrays (rotation[9], translation[3], centre[3]): a wrong length is
// an error, never a partial fill.
Status Ref::getNumbers(double* out, std::size_t n) const {
  CUBOID_TRY(requireType(Type::Array));
  if (value_->items.size() != n)
    return error(Errc::InvalidArgument, "must be an array of %zu numbers, got %zu elements", n, value_->items.size());
  for (std::size_t i = 0; i < n; ++i) CUBOID_TRY(at(i).get(&out[i]));
  return Status::ok();
}

// ---- Writing ----------------------------------------------------------------------------

namespace {
std::size_t writeNull(char* buf, std::size_t size) {
  if (size < 4) return 0;
  std::memcpy(buf, "null", 4);
  return 4;
}
}  // namespace

std::size_t formatNumber(char* buf, std::size_t size, double v) {
  if (!std::isfinite(v)) return writeNull(buf, size);
  // Fewest significant digits that read back as the same double (17 always suffice for IEEE
  // binary64), found in scientific form. The text is then written without an exponent when
  // the decimal exponent e is in -5 < e < 17, so 640 stays "640" and 0.0003 "0.0003" (%g
  // would write "6.4e+02": valid JSON, but not what a reader of an integer field expects).
  // std::to_chars/from_chars ignore the locale, unlike printf/strtod, and are exact, so every
  // platform writes the same text.
  char tmp[kMaxNumberChars];
  for (int precision = 1; precision <= 17; ++precision) {
    auto r = std::to_chars(tmp, tmp + sizeof tmp, v, std::chars_format::scientific, precision - 1);
    if (r.ec != std::errc()) return 0;
    double back = 0;
    const auto b = std::from_chars(tmp, r.ptr, back);
    if (b.ec != std::errc() || back != v) continue;
    const char* e = std::find(tmp, r.ptr, 'e');
    int exponent = 0;
    if (e != r.ptr) std::from_chars(e + (e[1] == '+' ? 2 : 1), r.ptr, exponent);
    if (exponent > -5 && exponent < 17) {
      const int decimals = std::max(0, precision - 1 - exponent);
      r = std::to_chars(tmp, tmp + sizeof tmp, v, std::chars_format::fixed, decimals);
      if (r.ec != std::errc()) return 0;
    }
    const auto n = static_cast<std::size_t>(r.ptr - tmp);
    if (n > size) return 0;
    std::memcpy(buf, tmp, n);
    return n;
  }
  return 0;  // not reached for finite doubles
}

// Fixed decimals are what the detection output needs: a stable width per field, and values
// that compare equal as text exactly when they round to the same grid point.
std::size_t formatFixed(char* buf, std::size_t size, double v, int decimals) {
  if (!std::isfinite(v)) return writeNull(buf, size);
  const auto r = std::to_chars(buf, buf + size, v, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) return 0;
  std::size_t n = static_cast<std::size_t>(r.ptr - buf);
  // "-0.0000" (a tiny negative rounded away) would differ between otherwise equal outputs.
  if (buf[0] == '-') {
    bool allZero = true;
    for (std::size_t i = 1; i < n; ++i) {
      if (buf[i] != '0' && buf[i] != '.') allZero = false;
    }
    if (allZero) {
      std::memmove(buf, buf + 1, n - 1);
      --n;
    }
  }
  return n;
}

// std::string convenience for writers that run at set-up or in tools (camera.json, truth).
void appendNumber(std::string& out, double v) {
  char buf[kMaxNumberChars];
  out.append(buf, formatNumber(buf, sizeof buf, v));
}

// Escapes only what JSON requires (quote, backslash, control bytes); other bytes, including
// UTF-8 sequences, are written as they are. Counts past `size` to report "does not fit"
// without writing out of bounds.
std::size_t formatString(char* buf, std::size_t size, const char* s) {
  std::size_t n = 0;
  auto put = [&](char c) {
    if (n < size) buf[n] = c;
    ++n;
  };
  put('"');
  for (const char* c = s; *c != '\0'; ++c) {
    const auto u = static_cast<unsigned char>(*c);
    if (u == '"' || u == '\\') {
      put('\\');
      put(*c);
    } else if (u < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", u);
      for (int i = 0; i < 6; ++i) put(esc[i]);
    } else {
      put(*c);
    }
  }
  put('"');
  return n <= size ? n : 0;
}

void appendString(std::string& out, const char* s) {
  char small[128];
  const std::size_t n = formatString(small, sizeof small, s);
  if (n != 0) {
    out.append(small, n);
    return;
  }
  // Long string: size it first, then format in place.
  std::string big(std::strlen(s) * 6 + 2, '\0');
  big.resize(formatString(&big[0], big.size(), s));
  out += big;
}

}  // namespace cuboid::io::json
