// SPDX-License-Identifier: MIT
// Colour-stage benchmarks on seeded 640x360 scenes (grass, sand, five bricks, noise), RGB and YUYV.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "color/color_stage.h"
#include "io/truth_jsonl.h"
#include "synth/scene_generator.h"
#include "tests/color/synthetic_scene.h"

namespace cuboid {
namespace {

constexpr int kWidth = 640, kHeight = 360;

// A few differently seeded scenes, so one lucky frame does not decide the number.
struct Scenes {
  std::vector<Image<Rgb8>> rgb;
  std::vector<std::vector<std::uint8_t>> yuyv;
  Scenes() {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      rgb.emplace_back(kWidth, kHeight);
      (void)test::paintScene(rgb.back(), seed);
      yuyv.push_back(test::toYuyv(rgb.back()));
    }
  }
};

const Scenes& scenes() {
  static const Scenes s;
  return s;
}

void BM_ColorStageRgb(benchmark::State& state) {
  ColorStage stage;
  if (!stage.configure(Config::defaults(), kWidth, kHeight).isOk()) state.SkipWithError("configure failed");
  const Scenes& s = scenes();
  std::size_t i = 0, candidates = 0;
  for (auto _ : state) {
    Frame f;
    f.rgb = s.rgb[i++ % s.rgb.size()].view();
    FrameStats stats;
    candidates = stage.process(f, stats).size();
    benchmark::DoNotOptimize(candidates);
  }
  state.counters["candidates"] = static_cast<double>(candidates);
  state.counters["mixed_cells"] = stage.classTable().mixedCellFraction();
  state.counters["yuv_mixed_cells"] = stage.classTable().yuvMixedCellFraction();
}

void BM_ColorStageYuyv(benchmark::State& state) {
  ColorStage stage;
  if (!stage.configure(Config::defaults(), kWidth, kHeight).isOk()) state.SkipWithError("configure failed");
  const Scenes& s = scenes();
  std::size_t i = 0, candidates = 0;
  for (auto _ : state) {
    Frame f;
    f.colorFormat = ColorFormat::Yuyv;
    const std::vector<std::uint8_t>& y = s.yuyv[i++ % s.yuyv.size()];
    f.yuyv = ImageView<const std::uint8_t>{kWidth, kHeight, kWidth * 2u, y.data()};
    FrameStats stats;
    candidates = stage.process(f, stats).size();
    benchmark::DoNotOptimize(candidates);
  }
  state.counters["candidates"] = static_cast<double>(candidates);
}

// The synthetic generator's scenes (src/synth): 8 rendered frames per scene.
const char* const kSynthScenes[] = {"easy", "medium", "hard", "distractors", "far"};

// Renders 8 colour frames of one of the generator's scenes (seed 2020); false, with the
// benchmark marked as skipped, when the scene is unknown or a frame does not render.
bool renderSynthFrames(benchmark::State& state, const char* name, std::vector<Image<Rgb8>>& frames) {
  const synth::SceneSpec* spec = synth::findScene(name);
  if (spec == nullptr) {
    state.SkipWithError("scene not found");
    return false;
  }
  synth::SceneGenerator gen(*spec, 2020);
  Image<std::uint16_t> depth(synth::kDepthWidth, synth::kDepthHeight);
  for (std::uint32_t i = 0; i < 8; ++i) {
    frames.emplace_back(kWidth, kHeight);
    io::TruthFrame truth;
    if (!gen.render(i, frames.back().view(), depth.view(), truth).isOk()) {
      state.SkipWithError("render failed");
      return false;
    }
  }
  return true;
}

void BM_ColorStageSynth(benchmark::State& state) {
  const char* name = kSynthScenes[state.range(0)];
  std::vector<Image<Rgb8>> frames;
  if (!renderSynthFrames(state, name, frames)) return;
  ColorStage stage;
  if (!stage.configure(Config::defaults(), kWidth, kHeight).isOk()) state.SkipWithError("configure failed");
  std::size_t i = 0, candidates = 0;
  for (auto _ : state) {
    Frame f;
    f.rgb = frames[i++ % frames.size()].view().asConst();
    FrameStats stats;
    candidates += stage.process(f, stats).size();
  }
  state.SetLabel(name);
  state.counters["candidates_per_frame"] = benchmark::Counter(static_cast<double>(candidates) / static_cast<double>(state.iterations()));
}

// The parts on their own: class labelling, and components on a labelled frame.
// Argument: 1 for labelImage's AVX2 path where the CPU has it, 0 for the 16-pixel path.
void BM_ClassLabelRgb(benchmark::State& state) {
  ClassTable table;
  if (!table.configure(Config::defaults().classes).isOk()) state.SkipWithError("configure failed");
  table.setWideSimd(state.range(0) != 0);
  state.SetLabel(table.wideSimd() ? "AVX2" : "16-pixel");
  Image<std::uint8_t> labels(kWidth, kHeight);
  const Scenes& s = scenes();
  std::size_t i = 0;
  for (auto _ : state) {
    table.labelImage(s.rgb[i++ % s.rgb.size()].view(), labels.view());
    benchmark::DoNotOptimize(labels.row(0));
  }
}

void BM_ClassLabelYuyv(benchmark::State& state) {
  ClassTable table;
  if (!table.configure(Config::defaults().classes).isOk()) state.SkipWithError("configure failed");
  Image<std::uint8_t> labels(kWidth, kHeight);
  const Scenes& s = scenes();
  std::size_t i = 0;
  for (auto _ : state) {
    const std::vector<std::uint8_t>& y = s.yuyv[i++ % s.yuyv.size()];
    const bool ok = table.labelYuyvImage(ImageView<const std::uint8_t>{kWidth, kHeight, kWidth * 2u, y.data()}, labels.view());
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(labels.row(0));
  }
}

// Class labelling alone on the synthetic generator's frames (ground of grass, sand, gravel:
// how often the labelImage pre-test can skip whole chunks depends on it).
void BM_ClassLabelSynth(benchmark::State& state) {
  const char* name = kSynthScenes[state.range(0)];
  std::vector<Image<Rgb8>> frames;
  if (!renderSynthFrames(state, name, frames)) return;
  ClassTable table;
  if (!table.configure(Config::defaults().classes).isOk()) state.SkipWithError("configure failed");
  table.setWideSimd(state.range(1) != 0);  // as BM_ClassLabelRgb's argument
  Image<std::uint8_t> labels(kWidth, kHeight);
  std::size_t i = 0;
  for (auto _ : state) {
    table.labelImage(frames[i++ % frames.size()].view().asConst(), labels.view());
    benchmark::DoNotOptimize(labels.row(0));
  }
  state.SetLabel(std::string(name) + (table.wideSimd() ? ", AVX2" : ", 16-pixel"));
}

// What the frame loop no longer pays: painting the 32-bit component map (on demand only).
void BM_ComponentMapPaint(benchmark::State& state) {
  ClassTable table;
  if (!table.configure(Config::defaults().classes).isOk()) state.SkipWithError("configure failed");
  Image<std::uint8_t> labels(kWidth, kHeight);
  table.labelImage(scenes().rgb[0].view(), labels.view());
  ComponentLabeler lab;
  if (!lab.configure(kWidth, kHeight, 4096).isOk()) state.SkipWithError("configure failed");
  for (auto _ : state) {
    const ComponentLabeler::Counts c = lab.label(labels.view().asConst(), 60);
    benchmark::DoNotOptimize(c);
    benchmark::DoNotOptimize(lab.componentMap().row(0));
  }
}

void BM_Components(benchmark::State& state) {
  ClassTable table;
  if (!table.configure(Config::defaults().classes).isOk()) state.SkipWithError("configure failed");
  Image<std::uint8_t> labels(kWidth, kHeight);
  table.labelImage(scenes().rgb[0].view(), labels.view());
  ComponentLabeler lab;
  if (!lab.configure(kWidth, kHeight, 4096).isOk()) state.SkipWithError("configure failed");
  for (auto _ : state) {
    const ComponentLabeler::Counts c = lab.label(labels.view().asConst(), 60);
    benchmark::DoNotOptimize(c);
  }
}

void BM_ClassTableConfigure(benchmark::State& state) {
  const Config cfg = Config::defaults();
  ClassTable table;
  for (auto _ : state) {
    const Status st = table.configure(cfg.classes);
    benchmark::DoNotOptimize(st.isOk());
  }
}

// Repetitions give the median the issue asks for (reported as *_median).
BENCHMARK(BM_ColorStageRgb)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK(BM_ColorStageYuyv)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK(BM_ColorStageSynth)->DenseRange(0, 4)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK(BM_ClassLabelRgb)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK(BM_ClassLabelYuyv)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK(BM_ClassLabelSynth)->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK(BM_ComponentMapPaint)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK(BM_Components)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK(BM_ClassTableConfigure)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace cuboid

BENCHMARK_MAIN();
