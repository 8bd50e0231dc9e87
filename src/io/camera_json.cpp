// SPDX-License-Identifier: MIT
// camera.json reader (over io/json) and writer with exact round-trip numbers.
#include "io/camera_json.h"

#include <cstring>

#include "io/json.h"

namespace cuboid::io {
namespace {

// Same bound as the Netpbm reader: a calibration never announces an image we could not read.
constexpr std::int64_t kMaxSide = 1 << 15;

// One stream's intrinsics, named as librealsense's rs2_intrinsics (width, height, fx, fy,
// ppx, ppy, model, coeffs; see ../shared/RECORDING.md). model and coeffs are optional: the
// contract's own example omits them for the depth stream.
Status readIntrinsics(const json::Ref& r, Intrinsics* out) {
  CUBOID_TRY(r.requireType(json::Type::Object));
  std::int64_t w = 0, h = 0;
  CUBOID_TRY(r["width"].getInt(&w, 1, kMaxSide));
  CUBOID_TRY(r["height"].getInt(&h, 1, kMaxSide));
  out->width = static_cast<int>(w);
  out->height = static_cast<int>(h);
  CUBOID_TRY(r["fx"].get(&out->fx));
  CUBOID_TRY(r["fy"].get(&out->fy));
  CUBOID_TRY(r["ppx"].get(&out->ppx));
  CUBOID_TRY(r["ppy"].get(&out->ppy));
  // Focal lengths are checked here too (validateCalibration does it again) so the error
  // carries the line of the bad value. NaN/inf cannot appear: JSON has no such numbers.
  for (const char* key : {"fx", "fy"}) {
    double f = 0;
    CUBOID_TRY(r[key].get(&f));
    if (!(f > 0)) return r[key].error(Errc::InvalidArgument, "= %g is not a positive focal length", f);
  }
  // Step: the lens model. librealsense's rs2_distortion has more models; the D435 reports
  // Brown-Conrady (or none) for both streams, and those are the two we can apply.
  const json::Ref model = r["model"];
  out->model = DistortionModel::None;
  if (model.exists()) {
    std::string name;
    CUBOID_TRY(model.get(&name));
    if (name == "none") {
      out->model = DistortionModel::None;
    } else if (name == "brown_conrady") {
      out->model = DistortionModel::BrownConrady;
    } else {
      return model.error(Errc::Unsupported, "= \"%s\" is not a supported model (none, brown_conrady)", name.c_str());
    }
  }
  for (double& c : out->coeffs) c = 0;
  if (r["coeffs"].exists()) CUBOID_TRY(r["coeffs"].getNumbers(out->coeffs, 5));
  return Status::ok();
}

// Always writes model and coeffs, so a written file states everything explicitly.
void writeIntrinsics(std::string& s, const char* name, const Intrinsics& in) {
  s += "  \"";
  s += name;
  s += "\": {\"width\": ";
  json::appendNumber(s, in.width);
  s += ", \"height\": ";
  json::appendNumber(s, in.height);
  const struct {
    const char* key;
    double v;
  } fields[] = {{"fx", in.fx}, {"fy", in.fy}, {"ppx", in.ppx}, {"ppy", in.ppy}};
  for (const auto& f : fields) {
    s += ", \"";
    s += f.key;
    s += "\": ";
    json::appendNumber(s, f.v);
  }
  s += ",\n            \"model\": ";
  s += in.model == DistortionModel::BrownConrady ? "\"brown_conrady\"" : "\"none\"";
  s += ", \"coeffs\": [";
  for (int i = 0; i < 5; ++i) {
    if (i > 0) s += ", ";
    json::appendNumber(s, in.coeffs[i]);
  }
  s += "]}";
}

void writeArray(std::string& s, const double* v, int n) {
  s += '[';
  for (int i = 0; i < n; ++i) {
    if (i > 0) s += ", ";
    json::appendNumber(s, v[i]);
  }
  s += ']';
}

}  // namespace

Result<CameraCalibration> parseCameraJson(ByteSpan bytes) {
  // camera.json is a few hundred bytes; 1 MiB is far beyond any honest file.
  json::ParseOptions options;
  options.maxBytes = std::size_t{1} << 20;
  options.maxDepth = 8;
  Result<json::Value> doc = json::parse(bytes, options);
  if (!doc.isOk()) return doc.status();
  const json::Ref root(doc.value());
  CUBOID_TRY(root.requireType(json::Type::Object));

  // Step 1: required keys, in the order of ../shared/RECORDING.md. Unknown keys are ignored.
  CameraCalibration c;
  CUBOID_TRY(root["depth_scale"].get(&c.depthScaleM));
  if (!(c.depthScaleM > 0)) return root["depth_scale"].error(Errc::InvalidArgument, "= %g is not positive", c.depthScaleM);
  CUBOID_TRY(readIntrinsics(root["depth"], &c.depth));
  CUBOID_TRY(readIntrinsics(root["color"], &c.color));
  const json::Ref ext = root["depth_to_color"];
  CUBOID_TRY(ext.requireType(json::Type::Object));
  CUBOID_TRY(ext["rotation"].getNumbers(c.depthToColor.rotation, 9));
  CUBOID_TRY(ext["translation"].getNumbers(c.depthToColor.translation, 3));

  // Step 2: the checks that involve several values (R R^T = I, det R = +1, to 1e-3) are
  // validateCalibration's. It knows no lines, so a rotation error is given the line of
  // "depth_to_color" here.
  Status valid = validateCalibration(c);
  if (!valid.isOk()) {
    const json::Value* rot = doc.value().find("depth_to_color");
    if (std::strncmp(valid.message(), "depth_to_color", 14) == 0 && rot != nullptr)
      valid.withContext("line %d", rot->line);
    return valid;
  }
  return c;
}

// Writing allocates (std::string); it runs once per recording, never in the frame loop.
std::string writeCameraJson(const CameraCalibration& calib) {
  // Layout follows the example in ../shared/RECORDING.md; numbers are shortest round-trip,
  // so write(parse(write(c))) is byte-identical.
  std::string s = "{\n  \"depth_scale\": ";
  json::appendNumber(s, calib.depthScaleM);
  s += ",\n";
  writeIntrinsics(s, "depth", calib.depth);
  s += ",\n";
  writeIntrinsics(s, "color", calib.color);
  s += ",\n  \"depth_to_color\": {\"rotation\": ";
  writeArray(s, calib.depthToColor.rotation, 9);
  s += ", \"translation\": ";
  writeArray(s, calib.depthToColor.translation, 3);
  s += "}\n}\n";
  return s;
}

}  // namespace cuboid::io
