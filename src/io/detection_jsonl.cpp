// SPDX-License-Identifier: MIT
// Detection lines: a non-allocating fixed-precision writer and a reader for tools and tests.
#include "io/detection_jsonl.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "io/json.h"

// The writer is called once per frame by `cuboid detect`, so it must not allocate: it
// appends into the caller's fixed buffer and prints numbers with std::to_chars at the fixed
// decimals of detection_jsonl.h. Fixed decimals (rather than shortest round-trip) make the
// text independent of float noise below the print grid and give the same bytes on x86-64
// and aarch64 for the same floats. The reader is for tools (eval, compare) and allocates.

namespace cuboid::io {
namespace {

// Appends into a caller's fixed buffer; once anything does not fit, the writer is "failed"
// and the caller returns 0 (a partial line must never be printed).
class LineWriter {
public:
  explicit LineWriter(MutableByteSpan out) : buf_(reinterpret_cast<char*>(out.data())), size_(out.size()) {}

  bool failed() const { return failed_; }
  std::size_t length() const { return failed_ ? 0 : n_; }

  // Literal punctuation and keys.
  void text(const char* s) {
    const std::size_t len = std::strlen(s);
    if (!reserve(len)) return;
    std::memcpy(buf_ + n_, s, len);
    n_ += len;
  }
  void fixed(double v, int decimals) {
    // Each number gets a 40-byte field; a value too wide for it (|v| >~ 1e34) is null.
    char tmp[40];
    std::size_t len = json::formatFixed(tmp, sizeof tmp, v, decimals);
    if (len == 0) {
      std::memcpy(tmp, "null", 4);
      len = 4;
    }
    put(tmp, len);
  }
  // Frame numbers, bbox corners and counters: exact integers, no decimals.
  void integer(long long v) {
    char tmp[24];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    put(tmp, static_cast<std::size_t>(r.ptr - tmp));
  }
  // A class or counter name, quoted and escaped in place.
  void string(const char* s) {
    if (failed_) return;
    const std::size_t len = json::formatString(buf_ + n_, size_ - n_, s);
    if (len == 0) {
      failed_ = true;
      return;
    }
    n_ += len;
  }
  // "[a, b, c]" of floats widened to double (exact) before formatting.
  void array(const float* v, int count, int decimals) {
    text("[");
    for (int i = 0; i < count; ++i) {
      if (i > 0) text(", ");
      fixed(static_cast<double>(v[i]), decimals);
    }
    text("]");
  }

private:
  bool reserve(std::size_t len) {
    if (failed_ || len > size_ - n_) failed_ = true;
    return !failed_;
  }
  void put(const char* s, std::size_t len) {
    if (!reserve(len)) return;
    std::memcpy(buf_ + n_, s, len);
    n_ += len;
  }

  char* buf_;
  std::size_t size_;
  std::size_t n_ = 0;
  bool failed_ = false;
};

// A class id outside the table is a caller bug, but the output must stay valid JSON.
const char* className(Span<const char* const> names, int id) {
  if (id < 0 || static_cast<std::size_t>(id) >= names.size() || names[static_cast<std::size_t>(id)] == nullptr)
    return "unknown";
  return names[static_cast<std::size_t>(id)];
}

// An optional number: absent or null gives NaN, anything else must be a number.
Status optionalNumber(const json::Ref& r, double* out) {
  *out = std::numeric_limits<double>::quiet_NaN();
  if (!r.exists() || r.value()->type == json::Type::Null) return Status::ok();
  return r.get(out);
}

Status optionalNumbers(const json::Ref& r, double* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = std::numeric_limits<double>::quiet_NaN();
  if (!r.exists()) return Status::ok();
  CUBOID_TRY(r.requireType(json::Type::Array));
  if (r.size() != n) return r.error(Errc::InvalidArgument, "must be an array of %zu numbers, got %zu elements", n, r.size());
  for (std::size_t i = 0; i < n; ++i) CUBOID_TRY(optionalNumber(r.at(i), &out[i]));
  return Status::ok();
}

}  // namespace

std::size_t formatDetectionLine(const FrameResult& result, Span<const char* const> classNames, MutableByteSpan out) {
  LineWriter w(out);
  // Step 1: the frame header; `ms` is the only wall-clock field, so tools that compare runs
  // byte for byte can drop exactly this one key.
  w.text("{\"frame\": ");
  w.integer(result.frame);
  w.text(", \"ms\": ");
  w.fixed(result.ms, kMsDecimals);
  // Step 2: confirmed bricks, in the detector's order.
  w.text(", \"detections\": [");
  for (std::size_t i = 0; i < result.detections.size(); ++i) {
    const Detection& d = result.detections[i];
    w.text(i == 0 ? "{\"color\": " : ", {\"color\": ");
    w.string(className(classNames, d.classId));
    w.text(", \"center\": ");
    w.array(d.centerM, 3, kCenterDecimals);
    w.text(", \"pixel\": ");
    w.array(d.pixel, 2, kPixelDecimals);
    w.text(", \"size\": ");
    w.array(d.sizeM, 2, kSizeDecimals);
    w.text(", \"yaw\": ");
    w.fixed(static_cast<double>(d.yawRad), kYawDecimals);
    w.text(", \"height\": ");
    w.fixed(static_cast<double>(d.heightM), kHeightDecimals);
    w.text(", \"score\": ");
    w.fixed(static_cast<double>(d.score), kScoreDecimals);
    w.text("}");
  }
  // Step 3: colour candidates that geometry did not confirm.
  w.text("], \"regions\": [");
  for (std::size_t i = 0; i < result.regions.size(); ++i) {
    const Region& r = result.regions[i];
    w.text(i == 0 ? "{\"color\": " : ", {\"color\": ");
    w.string(className(classNames, r.classId));
    w.text(", \"bbox\": [");
    for (int k = 0; k < 4; ++k) {
      if (k > 0) w.text(", ");
      w.integer(r.bbox[k]);
    }
    w.text("]}");
  }
  // Step 4: non-zero counters, so a capacity that bites is visible in the output.
  w.text("], \"stats\": {");
  bool first = true;
  for (int c = 0; c < static_cast<int>(Counter::kCount); ++c) {
    const std::uint32_t v = result.stats.counters[c];
    if (v == 0) continue;
    if (!first) w.text(", ");
    first = false;
    w.string(counterName(static_cast<Counter>(c)));
    w.text(": ");
    w.integer(v);
  }
  w.text("}}\n");
  return w.length();
}

// Reads what formatDetectionLine writes, and also hand-written or foreign lines that carry
// only the required keys (frame, detections[].color, detections[].center).
Result<ParsedFrame> parseDetectionLine(ByteSpan line, int lineNumber) {
  json::ParseOptions options;
  options.maxBytes = std::size_t{4} << 20;
  options.maxDepth = 8;
  options.firstLine = lineNumber;
  Result<json::Value> doc = json::parse(line, options);
  if (!doc.isOk()) return doc.status();
  const json::Ref root(doc.value());
  CUBOID_TRY(root.requireType(json::Type::Object));

  // Step 1: the frame header.
  ParsedFrame f;
  std::int64_t frame = 0;
  CUBOID_TRY(root["frame"].getInt(&frame, 0, std::numeric_limits<std::uint32_t>::max()));
  f.frame = static_cast<std::uint32_t>(frame);
  CUBOID_TRY(optionalNumber(root["ms"], &f.ms));

  // Step 2: detections; only colour and centre are required (what scoring needs).
  const json::Ref dets = root["detections"];
  if (dets.exists()) {
    CUBOID_TRY(dets.requireType(json::Type::Array));
    f.detections.resize(dets.size());
    for (std::size_t i = 0; i < dets.size(); ++i) {
      const json::Ref d = dets.at(i);
      ParsedDetection& p = f.detections[i];
      CUBOID_TRY(d.requireType(json::Type::Object));
      CUBOID_TRY(d["color"].get(&p.color));
      CUBOID_TRY(d["center"].getNumbers(p.center, 3));
      CUBOID_TRY(optionalNumbers(d["pixel"], p.pixel, 2));
      CUBOID_TRY(optionalNumbers(d["size"], p.size, 2));
      CUBOID_TRY(optionalNumber(d["yaw"], &p.yaw));
      CUBOID_TRY(optionalNumber(d["height"], &p.height));
      CUBOID_TRY(optionalNumber(d["score"], &p.score));
    }
  }
  // Step 3: unconfirmed regions, bbox as four integers.
  const json::Ref regs = root["regions"];
  if (regs.exists()) {
    CUBOID_TRY(regs.requireType(json::Type::Array));
    f.regions.resize(regs.size());
    for (std::size_t i = 0; i < regs.size(); ++i) {
      const json::Ref r = regs.at(i);
      ParsedRegion& p = f.regions[i];
      CUBOID_TRY(r.requireType(json::Type::Object));
      CUBOID_TRY(r["color"].get(&p.color));
      const json::Ref box = r["bbox"];
      CUBOID_TRY(box.requireType(json::Type::Array));
      if (box.size() != 4) return box.error(Errc::InvalidArgument, "must be an array of 4 integers, got %zu elements", box.size());
      for (std::size_t k = 0; k < 4; ++k) {
        std::int64_t v = 0;
        CUBOID_TRY(box.at(k).getInt(&v, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
        p.bbox[k] = static_cast<int>(v);
      }
    }
  }
  // Step 4: counters, kept in file order under whatever names they carry.
  const json::Ref stats = root["stats"];
  if (stats.exists()) {
    CUBOID_TRY(stats.requireType(json::Type::Object));
    for (const auto& m : stats.value()->members) {
      double v = 0;
      CUBOID_TRY(stats[m.first.c_str()].get(&v));
      f.stats.emplace_back(m.first, v);
    }
  }
  return f;
}

// JSON Lines: one document a line; the line number is passed down so errors point into
// the file, not into the line.
Result<std::vector<ParsedFrame>> parseDetectionJsonl(ByteSpan bytes) {
  std::vector<ParsedFrame> frames;
  std::size_t pos = 0;
  int lineNo = 0;
  while (pos < bytes.size()) {
    ++lineNo;
    std::size_t end = pos;
    while (end < bytes.size() && bytes[end] != '\n') ++end;
    const ByteSpan line = bytes.subspan(pos, end - pos);
    pos = end + 1;
    bool blank = true;
    for (unsigned char c : line) {
      if (c != ' ' && c != '\t' && c != '\r') blank = false;
    }
    if (blank) continue;
    Result<ParsedFrame> f = parseDetectionLine(line, lineNo);
    if (!f.isOk()) return f.status();
    frames.push_back(std::move(f.value()));
  }
  return frames;
}

}  // namespace cuboid::io
