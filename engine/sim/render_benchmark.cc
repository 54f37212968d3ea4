// Render speed: the demo preset's frame sets must render at its frame rate on
// one core (the live pipeline uses the Simulator as its frame source).
//   real_time_factor = frame sets rendered per second / scenario frame rate
// (>= 1 means real time). Also the other presets, and observation mode.
#include <benchmark/benchmark.h>

#include "engine/sim/presets.h"
#include "engine/sim/simulator.h"

namespace skywatch::sim {
namespace {

void RenderPreset(benchmark::State& state, const std::string& name) {
  Simulator sim(PresetScenario(name), 1);
  std::vector<cv::Mat> images;
  sim.Render(&images);  // builds the per-camera caches
  for (auto _ : state) {
    benchmark::DoNotOptimize(sim.Render(&images));
  }
  const double sets = static_cast<double>(state.iterations());
  state.counters["frame_sets_per_s"] = benchmark::Counter(sets, benchmark::Counter::kIsRate);
  state.counters["real_time_factor"] =
      benchmark::Counter(sets / sim.frame_rate(), benchmark::Counter::kIsRate);
  state.counters["cameras"] = static_cast<double>(images.size());
  state.counters["megapixels_per_set"] =
      static_cast<double>(images.size() * images[0].total()) * 1e-6;
}

void BM_RenderDemo(benchmark::State& s) { RenderPreset(s, "demo"); }
void BM_RenderCrossing(benchmark::State& s) { RenderPreset(s, "crossing"); }
void BM_RenderSwarm(benchmark::State& s) { RenderPreset(s, "swarm"); }
void BM_RenderCalibrationFlight(benchmark::State& s) { RenderPreset(s, "calibration-flight"); }
void BM_RenderWeather(benchmark::State& s) { RenderPreset(s, "weather"); }
void BM_RenderMixed(benchmark::State& s) { RenderPreset(s, "mixed"); }
BENCHMARK(BM_RenderDemo)->Unit(benchmark::kMillisecond)->MinTime(3);
BENCHMARK(BM_RenderCrossing)->Unit(benchmark::kMillisecond)->MinTime(2);
BENCHMARK(BM_RenderSwarm)->Unit(benchmark::kMillisecond)->MinTime(2);
BENCHMARK(BM_RenderCalibrationFlight)->Unit(benchmark::kMillisecond)->MinTime(2);
BENCHMARK(BM_RenderWeather)->Unit(benchmark::kMillisecond)->MinTime(2);
BENCHMARK(BM_RenderMixed)->Unit(benchmark::kMillisecond)->MinTime(2);

// Observation mode: whole demo scenario (30 s) without images.
void BM_ObservationsDemo(benchmark::State& state) {
  const Scenario s = PresetScenario("demo");
  for (auto _ : state) benchmark::DoNotOptimize(GenerateObservations(s, 1));
  state.counters["frames_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * s.NumFrames()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ObservationsDemo)->Unit(benchmark::kMillisecond);

// Building a camera's caches (once, when the simulator starts rendering).
void BM_SimulatorStartup(benchmark::State& state) {
  const Scenario s = PresetScenario("demo");
  for (auto _ : state) {
    Simulator sim(s, 1);
    std::vector<cv::Mat> images;
    sim.Render(&images);
  }
}
BENCHMARK(BM_SimulatorStartup)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
}  // namespace skywatch::sim

BENCHMARK_MAIN();
