// SPDX-License-Identifier: MIT
// Configuration file parsing and writing, table-driven so that every field is named once.
#include "io/config_json.h"

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "io/json.h"

namespace cuboid::io {
namespace {

enum class Kind { Int, Float, U32 };

struct Field {
  const char* key;
  Kind kind;
  std::size_t offset;
};

#define CUBOID_CONFIG_FIELD(Struct, kind, name) \
  Field { #name, Kind::kind, offsetof(Struct, name) }

// Every field of each parameter struct, in the order written to files.
const Field kColorFields[] = {
    CUBOID_CONFIG_FIELD(ColorParams, Int, minAreaPx),
    CUBOID_CONFIG_FIELD(ColorParams, Float, polygonEpsilonPx),
    CUBOID_CONFIG_FIELD(ColorParams, Int, maxPolygonVertices),
    CUBOID_CONFIG_FIELD(ColorParams, Float, raggedMinFill),
    CUBOID_CONFIG_FIELD(ColorParams, Float, voteMaxOverlap),
    CUBOID_CONFIG_FIELD(ColorParams, Float, roiEnlarge),
    CUBOID_CONFIG_FIELD(ColorParams, Int, roiMarginPx),
};
const Field kGeometryFields[] = {
    CUBOID_CONFIG_FIELD(GeometryParams, Float, planeDistanceM),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, maxPlaneDistanceM),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, noiseRmsAt1mM),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, noiseSigmas),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, ransacConfidence),
    CUBOID_CONFIG_FIELD(GeometryParams, Int, ransacMaxIterations),
    CUBOID_CONFIG_FIELD(GeometryParams, Int, ransacEvalPoints),
    CUBOID_CONFIG_FIELD(GeometryParams, Int, minPlaneInliers),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, clusterToleranceM),
    CUBOID_CONFIG_FIELD(GeometryParams, Int, minClusterPoints),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, minDepthM),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, maxDepthM),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, maxConfirmRangeM),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, heightToleranceM),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, sizeToleranceFrac),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, sizeToleranceM),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, maxCentreShiftM),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, areaToleranceFrac),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, maxTiltRad),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, groundMatchM),
    CUBOID_CONFIG_FIELD(GeometryParams, Int, maxStackLevels),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, silhouetteNoiseRatio),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, colorFitMaxShiftM),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, colorFitMinRangeM),
    CUBOID_CONFIG_FIELD(GeometryParams, Int, maxSplitBricks),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, maxPlateGapM),
    CUBOID_CONFIG_FIELD(GeometryParams, Float, maxNoiseGain),
    CUBOID_CONFIG_FIELD(GeometryParams, Int, roiPointStride),
    CUBOID_CONFIG_FIELD(GeometryParams, Int, roiTargetPoints),
    CUBOID_CONFIG_FIELD(GeometryParams, Int, groundSampleStride),
    CUBOID_CONFIG_FIELD(GeometryParams, Int, edgeMarginPx),
    CUBOID_CONFIG_FIELD(GeometryParams, U32, seed),
};
const Field kCapacityFields[] = {
    CUBOID_CONFIG_FIELD(Capacities, Int, maxComponents),
    CUBOID_CONFIG_FIELD(Capacities, Int, maxContourPoints),
    CUBOID_CONFIG_FIELD(Capacities, Int, maxCandidates),
    CUBOID_CONFIG_FIELD(Capacities, Int, maxRoiPoints),
    CUBOID_CONFIG_FIELD(Capacities, Int, maxPlanes),
    CUBOID_CONFIG_FIELD(Capacities, Int, maxClusters),
    CUBOID_CONFIG_FIELD(Capacities, Int, maxDetections),
    CUBOID_CONFIG_FIELD(Capacities, Int, maxRegions),
};
#undef CUBOID_CONFIG_FIELD

// Every field is 4 bytes, so a struct whose size disagrees with its table has a field the
// table forgot: caught at compile time, not by a user whose key is silently ignored.
static_assert(sizeof(ColorParams) == 4 * (sizeof kColorFields / sizeof(Field)), "kColorFields misses a field");
static_assert(sizeof(GeometryParams) == 4 * (sizeof kGeometryFields / sizeof(Field)), "kGeometryFields misses a field");
static_assert(sizeof(Capacities) == 4 * (sizeof kCapacityFields / sizeof(Field)), "kCapacityFields misses a field");

struct Section {
  const char* name;
  const Field* fields;
  std::size_t count;
  std::size_t offset;  // of the struct inside Config
};
const Section kSections[] = {
    {"color", kColorFields, sizeof kColorFields / sizeof(Field), offsetof(Config, color)},
    {"geometry", kGeometryFields, sizeof kGeometryFields / sizeof(Field), offsetof(Config, geometry)},
    {"capacities", kCapacityFields, sizeof kCapacityFields / sizeof(Field), offsetof(Config, capacities)},
};

void* fieldPtr(Config& c, const Section& s, const Field& f) {
  return reinterpret_cast<unsigned char*>(&c) + s.offset + f.offset;
}
const void* fieldPtr(const Config& c, const Section& s, const Field& f) {
  return reinterpret_cast<const unsigned char*>(&c) + s.offset + f.offset;
}

// A float in its shortest decimal form ("0.1", not the double 0.10000000149011612), which
// reads back to the same float.
void appendFloat(std::string& out, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

Status unknownKeys(const json::Ref& object, const char* const* known, std::size_t n) {
  for (const auto& member : object.value()->members) {
    bool ok = false;
    for (std::size_t i = 0; i < n && !ok; ++i) ok = member.first == known[i];
    if (!ok) return object[member.first.c_str()].error(Errc::InvalidArgument, "is not a known key");
  }
  return Status::ok();
}

Status readSection(const json::Ref& ref, const Section& s, Config& c) {
  CUBOID_TRY(ref.requireType(json::Type::Object));
  for (const auto& member : ref.value()->members) {
    const Field* field = nullptr;
    for (std::size_t i = 0; i < s.count && field == nullptr; ++i) {
      if (member.first == s.fields[i].key) field = &s.fields[i];
    }
    const json::Ref v = ref[member.first.c_str()];
    if (field == nullptr) return v.error(Errc::InvalidArgument, "is not a known key");
    void* p = fieldPtr(c, s, *field);
    switch (field->kind) {
      case Kind::Int: {
        std::int64_t x = 0;
        CUBOID_TRY(v.getInt(&x, INT32_MIN, INT32_MAX));
        *static_cast<int*>(p) = static_cast<int>(x);
        break;
      }
      case Kind::U32: {
        std::int64_t x = 0;
        CUBOID_TRY(v.getInt(&x, 0, UINT32_MAX));
        *static_cast<std::uint32_t*>(p) = static_cast<std::uint32_t>(x);
        break;
      }
      case Kind::Float:
        CUBOID_TRY(v.get(static_cast<float*>(p)));
        break;
    }
  }
  return Status::ok();
}

Status readIntPair(const json::Ref& ref, int* lo, int* hi, int maxValue) {
  double v[2];
  CUBOID_TRY(ref.getNumbers(v, 2));
  for (double x : v) {
    if (x != static_cast<double>(static_cast<int>(x)) || x < 0 || x > maxValue)
      return ref.error(Errc::OutOfRange, "must hold whole numbers in 0..%d", maxValue);
  }
  *lo = static_cast<int>(v[0]);
  *hi = static_cast<int>(v[1]);
  return Status::ok();
}

Status readClass(const json::Ref& ref, BrickClass& k) {
  CUBOID_TRY(ref.requireType(json::Type::Object));
  static const char* const kKeys[] = {"name", "hsv", "size", "draw"};
  CUBOID_TRY(unknownKeys(ref, kKeys, 4));
  CUBOID_TRY(ref["name"].get(&k.name));
  const json::Ref hsv = ref["hsv"];
  CUBOID_TRY(hsv.requireType(json::Type::Array));
  k.hsv.clear();
  for (std::size_t i = 0; i < hsv.size(); ++i) {
    const json::Ref box = hsv.at(i);
    CUBOID_TRY(box.requireType(json::Type::Object));
    static const char* const kBoxKeys[] = {"h", "s", "v"};
    CUBOID_TRY(unknownKeys(box, kBoxKeys, 3));
    HsvBox b;
    CUBOID_TRY(readIntPair(box["h"], &b.hMin, &b.hMax, 180));
    CUBOID_TRY(readIntPair(box["s"], &b.sMin, &b.sMax, 255));
    CUBOID_TRY(readIntPair(box["v"], &b.vMin, &b.vMax, 255));
    k.hsv.push_back(b);
  }
  double size[3];
  CUBOID_TRY(ref["size"].getNumbers(size, 3));
  k.lengthM = static_cast<float>(size[0]);
  k.widthM = static_cast<float>(size[1]);
  k.heightM = static_cast<float>(size[2]);
  if (ref["draw"].exists()) {
    double rgb[3];
    CUBOID_TRY(ref["draw"].getNumbers(rgb, 3));
    for (double x : rgb) {
      if (x != static_cast<double>(static_cast<int>(x)) || x < 0 || x > 255)
        return ref["draw"].error(Errc::OutOfRange, "must hold whole numbers in 0..255");
    }
    k.drawColor = Rgb8{static_cast<std::uint8_t>(rgb[0]), static_cast<std::uint8_t>(rgb[1]),
                       static_cast<std::uint8_t>(rgb[2])};
  }
  return Status::ok();
}

}  // namespace

Result<Config> parseConfigJson(ByteSpan text) {
  json::ParseOptions opts;
  opts.maxBytes = std::size_t{1} << 20;
  Result<json::Value> doc = json::parse(text, opts);
  if (!doc.isOk()) return doc.status();
  const json::Ref root(doc.value());
  CUBOID_TRY(root.requireType(json::Type::Object));
  static const char* const kTop[] = {"classes", "color", "geometry", "capacities", "comment"};
  CUBOID_TRY(unknownKeys(root, kTop, 5));

  Config c = Config::defaults();
  if (root["classes"].exists()) {
    const json::Ref classes = root["classes"];
    CUBOID_TRY(classes.requireType(json::Type::Array));
    c.classes.clear();
    for (std::size_t i = 0; i < classes.size(); ++i) {
      BrickClass k;
      CUBOID_TRY(readClass(classes.at(i), k));
      c.classes.push_back(k);
    }
  }
  for (const Section& s : kSections) {
    if (root[s.name].exists()) CUBOID_TRY(readSection(root[s.name], s, c));
  }
  CUBOID_TRY(c.validate());
  return c;
}

std::string writeConfigJson(const Config& c) {
  std::string out = "{\n  \"classes\": [\n";
  for (std::size_t i = 0; i < c.classes.size(); ++i) {
    const BrickClass& k = c.classes[i];
    out += "    {\"name\": ";
    json::appendString(out, k.name.c_str());
    out += ", \"size\": [";
    appendFloat(out, k.lengthM);
    out += ", ";
    appendFloat(out, k.widthM);
    out += ", ";
    appendFloat(out, k.heightM);
    out += "],\n     \"hsv\": [";
    for (std::size_t b = 0; b < k.hsv.size(); ++b) {
      const HsvBox& h = k.hsv[b];
      out += b ? ", " : "";
      out += "{\"h\": [" + std::to_string(h.hMin) + ", " + std::to_string(h.hMax) + "], \"s\": [" +
             std::to_string(h.sMin) + ", " + std::to_string(h.sMax) + "], \"v\": [" + std::to_string(h.vMin) + ", " +
             std::to_string(h.vMax) + "]}";
    }
    out += "],\n     \"draw\": [" + std::to_string(k.drawColor.r) + ", " + std::to_string(k.drawColor.g) + ", " +
           std::to_string(k.drawColor.b) + "]}";
    out += i + 1 < c.classes.size() ? ",\n" : "\n";
  }
  out += "  ]";
  for (const Section& s : kSections) {
    out += ",\n  \"";
    out += s.name;
    out += "\": {\n";
    for (std::size_t i = 0; i < s.count; ++i) {
      const Field& f = s.fields[i];
      const void* p = fieldPtr(c, s, f);
      out += "    \"";
      out += f.key;
      out += "\": ";
      switch (f.kind) {
        case Kind::Int: out += std::to_string(*static_cast<const int*>(p)); break;
        case Kind::U32: out += std::to_string(*static_cast<const std::uint32_t*>(p)); break;
        case Kind::Float: appendFloat(out, *static_cast<const float*>(p)); break;
      }
      out += i + 1 < s.count ? ",\n" : "\n";
    }
    out += "  }";
  }
  out += "\n}\n";
  return out;
}

}  // namespace cuboid::io
