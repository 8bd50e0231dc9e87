// SPDX-License-Identifier: MIT
// truth.jsonl reader (one JSON object a line) and line writer.
#include "io/truth_jsonl.h"

#include <limits>

#include "io/json.h"

// truth.jsonl is read once by `cuboid eval` and written by `cuboid synth`; both sides
// allocate freely. The reader is strict (required keys, increasing frames) because a
// silently misread truth file would corrupt every precision/recall number built on it.

namespace cuboid::io {
namespace {

// One line's object: {"frame": N, "bricks": [{"color", "center": [x, y, z], "visible"}]}.
// Unknown keys are ignored, as in camera.json, so labelling tools may add their own.
Status parseTruthObject(const json::Value& v, TruthFrame* out) {
  const json::Ref root(v);
  CUBOID_TRY(root.requireType(json::Type::Object));
  std::int64_t frame = 0;
  CUBOID_TRY(root["frame"].getInt(&frame, 0, std::numeric_limits<std::uint32_t>::max()));
  out->frame = static_cast<std::uint32_t>(frame);
  const json::Ref bricks = root["bricks"];
  CUBOID_TRY(bricks.requireType(json::Type::Array));
  out->bricks.resize(bricks.size());
  for (std::size_t i = 0; i < bricks.size(); ++i) {
    const json::Ref b = bricks.at(i);
    CUBOID_TRY(b.requireType(json::Type::Object));
    TruthBrick& t = out->bricks[i];
    CUBOID_TRY(b["color"].get(&t.color));
    if (t.color.empty()) return b["color"].error(Errc::InvalidArgument, "is empty");
    CUBOID_TRY(b["center"].getNumbers(t.center, 3));
    // `visible` decides whether a brick counts for recall, so it is required, not guessed.
    CUBOID_TRY(b["visible"].get(&t.visible));
  }
  return Status::ok();
}

}  // namespace

Result<std::vector<TruthFrame>> parseTruthJsonl(ByteSpan bytes) {
  std::vector<TruthFrame> frames;
  std::size_t pos = 0;
  int lineNo = 0;
  // Step 1: split into lines ("\n", optional "\r"); blank lines are allowed and skipped.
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
    // Step 2: each line is one JSON document; errors carry the file's line number.
    json::ParseOptions options;
    options.maxBytes = std::size_t{1} << 20;
    options.maxDepth = 8;
    options.firstLine = lineNo;
    Result<json::Value> doc = json::parse(line, options);
    if (!doc.isOk()) return doc.status();
    TruthFrame f;
    CUBOID_TRY(parseTruthObject(doc.value(), &f));
    // Step 3: one line a frame, in frame order, as the replay and the scorer assume.
    if (!frames.empty() && f.frame <= frames.back().frame)
      return Status::error(Errc::InvalidArgument, "line %d: \"frame\" %u does not follow frame %u", lineNo, f.frame,
                           frames.back().frame);
    frames.push_back(std::move(f));
  }
  return frames;
}

// Key order and spacing follow the example in ../shared/RECORDING.md; numbers are shortest
// round-trip, so parse -> write reproduces a written file byte for byte.
std::string writeTruthLine(const TruthFrame& frame) {
  std::string s = "{\"frame\": ";
  json::appendNumber(s, frame.frame);
  s += ", \"bricks\": [";
  for (std::size_t i = 0; i < frame.bricks.size(); ++i) {
    const TruthBrick& b = frame.bricks[i];
    if (i > 0) s += ", ";
    s += "{\"color\": ";
    json::appendString(s, b.color.c_str());
    s += ", \"center\": [";
    for (int k = 0; k < 3; ++k) {
      if (k > 0) s += ", ";
      json::appendNumber(s, b.center[k]);
    }
    s += "], \"visible\": ";
    s += b.visible ? "true" : "false";
    s += '}';
  }
  s += "]}\n";
  return s;
}

}  // namespace cuboid::io
