// SPDX-License-Identifier: MIT
// D435Source::next() against the fake D435: the per-frame cost of the capture path
// (poll, 2x DQBUF/QBUF, drop checks, pairing). The fake's own "DMA" (a memcpy of each frame
// into the buffer) is included, so this is an upper bound of our share on real hardware.
#include <benchmark/benchmark.h>

#include "drivers/d435_source.h"
#include "fake_sys.h"

namespace {

void runSource(benchmark::State& state, const cuboid::D435Options& opt, bool drops) {
  cuboid::fake::FakeSys sys;
  if (drops) {
    sys.faults.shortDepthEvery = 5;
    sys.faults.errorColorEvery = 7;
  }
  if (!sys.loadDirectory(CUBOID_SOURCE_DIR "/fixtures/devices/d435").isOk()) {
    state.SkipWithError("fixtures/devices/d435 not loadable");
    return;
  }
  cuboid::D435Source src(sys, opt);
  const cuboid::Status s = src.open("auto");
  if (!s.isOk()) {
    state.SkipWithError(s.message());
    return;
  }
  cuboid::Frame f;
  for (auto _ : state) {
    cuboid::Result<cuboid::SourceState> r = src.next(f);
    benchmark::DoNotOptimize(f.depth.data);
    if (!r.isOk()) state.SkipWithError(r.status().message());
  }
  state.counters["frames"] = static_cast<double>(src.stats().frames);
}

void BM_D435SourceNext_848x480_640x360(benchmark::State& state) { runSource(state, cuboid::D435Options{}, false); }
BENCHMARK(BM_D435SourceNext_848x480_640x360);

void BM_D435SourceNext_WithDrops(benchmark::State& state) {
  // The same with the fault mix of a bad cable: every 5th depth short, every 7th colour flagged.
  runSource(state, cuboid::D435Options{}, true);
}
BENCHMARK(BM_D435SourceNext_WithDrops);

}  // namespace

BENCHMARK_MAIN();
