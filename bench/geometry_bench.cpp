// SPDX-License-Identifier: MIT
// Geometry stage cost per ROI and per frame on a ray-cast synthetic scene (Google Benchmark).
#include <benchmark/benchmark.h>

#include "../tests/geometry/synthetic_depth.h"
#include "geometry/geometry_stage.h"

namespace {

using namespace cuboid;

// One scene for all benchmarks: D435 848x480 depth, a camera 2 m up pitched 57 degrees,
// a red, a green and a blue brick where the optical axis meets the ground.
struct Fixture {
  test::SynthScene scene;
  Image<std::uint16_t> depth;
  Image<std::uint8_t> classMap;
  RoiRequest reqs[3];
  GeometryStage stage;
  FixedVector<Detection> out{32};
  Fixture() {
    scene.cameraHeightM = 2.0f;
    scene.pitchRad = 1.0f;
    for (int i = 0; i < 3; ++i) {
      test::SynthBox box;
      box.classId = i;
      box.lengthM = i == 0 ? 0.3f : (i == 1 ? 0.6f : 1.2f);
      box.a = -0.6f + 0.6f * static_cast<float>(i);
      box.yawRad = 1.5707963f;
      box.b = scene.axisB();
      scene.boxes.push_back(box);
    }
    scene.renderDepth(depth);
    scene.renderClassMap(classMap);
    (void)stage.configure(Config::defaults(), scene.calib);
    for (int i = 0; i < 3; ++i) {
      reqs[i].classId = i;
      scene.colorRoi(static_cast<std::size_t>(i), reqs[i].colorRoi);
      reqs[i].classMap = classMap.view().asConst();
    }
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_BeginFrame(benchmark::State& state) {
  Fixture& f = fixture();
  FrameStats stats;
  for (auto _ : state) {
    f.stage.beginFrame(f.depth.view().asConst(), stats);
    benchmark::DoNotOptimize(f.stage.frameGround());
  }
}
BENCHMARK(BM_BeginFrame)->Unit(benchmark::kMicrosecond);

// One ROI per class (arg = class: 0 red, 1 green, 2 blue).
void BM_VerifyRoi(benchmark::State& state) {
  Fixture& f = fixture();
  FrameStats stats;
  f.stage.beginFrame(f.depth.view().asConst(), stats);
  const RoiRequest& req = f.reqs[state.range(0)];
  int confirmed = 0;
  for (auto _ : state) {
    f.out.clear();
    confirmed += f.stage.verify(req, f.depth.view().asConst(), f.out, stats) == RoiOutcome::Confirmed;
  }
  state.counters["confirmed"] = benchmark::Counter(confirmed, benchmark::Counter::kAvgIterations);
  state.counters["points"] = f.stage.lastRoi().points;
}
BENCHMARK(BM_VerifyRoi)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

// A whole frame: the frame ground plus the three ROIs.
void BM_Frame(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    FrameStats stats;
    f.out.clear();
    f.stage.beginFrame(f.depth.view().asConst(), stats);
    for (const RoiRequest& r : f.reqs) f.stage.verify(r, f.depth.view().asConst(), f.out, stats);
    benchmark::DoNotOptimize(f.out.size());
  }
}
BENCHMARK(BM_Frame)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
