// SPDX-License-Identifier: MIT
// Test helper: a SynthScene (../geometry/synthetic_depth.h) as a full RGB + depth frame or recording.
#pragma once

#include <cstdint>
#include <string>

#include "../geometry/synthetic_depth.h"
#include "cuboid/config.h"
#include "cuboid/frame.h"
#include "drivers/recording_writer.h"
#include "io/truth_jsonl.h"
#include "platform/sys.h"

namespace cuboid::test {

/// Class id of a box that is painted grey (no brick colour).
constexpr int kGreyBox = 200;

/// The images of one scene: colour painted from the colour-camera class map with each
/// class's drawColor (all inside the default HSV boxes), grey boxes and a dull grey-brown
/// ground that no class accepts; depth ray-cast with the scene's noise and holes.
struct SceneFrame {
  Image<Rgb8> rgb;
  Image<std::uint16_t> depth;
  Frame frame;

  void render(const SynthScene& scene, const Config& config, std::uint32_t number = 0) {
    Image<std::uint8_t> map;
    scene.renderClassMap(map);
    rgb.allocate(map.width(), map.height());
    for (int y = 0; y < map.height(); ++y) {
      for (int x = 0; x < map.width(); ++x) {
        const int label = map.at(x, y);
        Rgb8 c{118, 112, 104};  // ground: saturation ~30/255, below every class's sMin
        if (label == kGreyBox + 1) {
          c = Rgb8{128, 128, 128};
        } else if (label >= 1 && static_cast<std::size_t>(label) <= config.classes.size()) {
          c = config.classes[static_cast<std::size_t>(label - 1)].drawColor;
        }
        rgb.at(x, y) = c;
      }
    }
    scene.renderDepth(depth);
    frame = Frame{};
    frame.number = number;
    frame.colorFormat = ColorFormat::Rgb8;
    frame.rgb = rgb.view().asConst();
    frame.depth = depth.view().asConst();
  }
};

/// Writes `frames` renders of the scene (seed varied per frame) as a recording with truth
/// (every box of a brick class visible) into `dir`. Returns the error message or "".
inline std::string writeSceneRecording(SynthScene scene, const Config& config, const std::string& dir, int frames) {
  auto w = RecordingWriter::create(posixSys(), dir.c_str(), scene.calib);
  if (!w.isOk()) return w.status().message();
  for (int f = 0; f < frames; ++f) {
    scene.seed = 7 + static_cast<std::uint64_t>(f);
    SceneFrame sf;
    sf.render(scene, config, static_cast<std::uint32_t>(f));
    Status s = w.value()->writeFrame(static_cast<std::uint32_t>(f), sf.rgb.view().asConst(), sf.depth.view().asConst());
    if (!s.isOk()) return s.message();
    io::TruthFrame t;
    t.frame = static_cast<std::uint32_t>(f);
    for (std::size_t i = 0; i < scene.boxes.size(); ++i) {
      const int k = scene.boxes[i].classId;
      if (k < 0 || static_cast<std::size_t>(k) >= config.classes.size()) continue;
      io::TruthBrick b;
      b.color = config.classes[static_cast<std::size_t>(k)].name;
      const Point3f c = scene.topCenter(i);
      b.center[0] = c.x;
      b.center[1] = c.y;
      b.center[2] = c.z;
      b.visible = true;
      t.bricks.push_back(b);
    }
    s = w.value()->appendTruth(t);
    if (!s.isOk()) return s.message();
  }
  const Status s = w.value()->close();
  return s.isOk() ? "" : s.message();
}

}  // namespace cuboid::test
