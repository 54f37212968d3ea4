// Tracking 50 targets: time per frame of Tracker::Update on a synthetic
// stream (10 % misses, clutter), tracks already confirmed.
#include <benchmark/benchmark.h>

#include <random>

#include "engine/tracking/synthetic_stream.h"
#include "engine/tracking/tracker.h"

namespace skywatch {
namespace {

std::vector<SyntheticFrame> Stream(int num_targets) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<SyntheticTarget> targets;
  for (int k = 0; k < num_targets; ++k) {
    SyntheticTarget t;
    t.id = k + 1;
    t.trajectory.origin = Eigen::Vector3d(-150 + 300 * u(rng), 20 + 200 * u(rng), 10 + 60 * u(rng));
    const double heading = 6.283185307 * u(rng);
    t.trajectory.velocity =
        (4 + 10 * u(rng)) * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
    t.trajectory.weave_amplitude_m = 2.0 * u(rng);
    t.trajectory.weave_period_s = 6 + 6 * u(rng);
    targets.push_back(t);
  }
  SyntheticStreamOptions so;
  so.duration_s = 20.0;
  so.clutter_per_frame = 3.0;
  so.near_clutter_per_frame = 0.5;
  so.clutter_min = Eigen::Vector3d(-250, -50, 2);
  so.clutter_max = Eigen::Vector3d(250, 350, 90);
  return GenerateStream(targets, so);
}

void BM_TrackerUpdate(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<SyntheticFrame> frames = Stream(n);
  constexpr size_t kWarmup = 30;  // frames to confirm the tracks, untimed
  Tracker tracker;
  size_t f = 0;
  auto restart = [&] {
    tracker = Tracker();
    for (f = 0; f < kWarmup; ++f) tracker.Update(frames[f].frame, frames[f].time, frames[f].points);
  };
  restart();
  std::int64_t reported = 0;
  for (auto _ : state) {
    if (f == frames.size()) {
      state.PauseTiming();
      restart();
      state.ResumeTiming();
    }
    const auto out = tracker.Update(frames[f].frame, frames[f].time, frames[f].points);
    reported += static_cast<std::int64_t>(out.size());
    benchmark::DoNotOptimize(out.data());
    ++f;
  }
  state.counters["tracks_per_frame"] =
      benchmark::Counter(static_cast<double>(reported), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_TrackerUpdate)->Arg(10)->Arg(50)->Arg(100)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace skywatch

BENCHMARK_MAIN();
