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

// Times Tracker::Update on frames[kWarmup..] with points[f] (the frame's
// own points when null) and bearings[f] (none when null); the warm-up
// confirms the tracks on every frame's points, untimed; the stream restarts
// when it ends.
void RunUpdates(benchmark::State& state, const std::vector<SyntheticFrame>& frames,
                const std::vector<std::vector<LocalizedPoint>>* points = nullptr,
                const std::vector<std::vector<BearingObservation>>* bearings = nullptr) {
  const std::vector<BearingObservation> no_bearings;
  constexpr size_t kWarmup = 30;
  Tracker tracker;
  size_t f = 0;
  auto restart = [&] {
    tracker = Tracker();
    for (f = 0; f < kWarmup; ++f) tracker.Update(frames[f].frame, frames[f].time, frames[f].points);
  };
  restart();
  std::int64_t reported = 0, bearing_updates = 0;
  for (auto _ : state) {
    if (f == frames.size()) {
      state.PauseTiming();
      restart();
      state.ResumeTiming();
    }
    const std::int64_t before = tracker.stats().bearing_updates;
    const auto out =
        tracker.Update(frames[f].frame, frames[f].time, points ? (*points)[f] : frames[f].points,
                       bearings ? (*bearings)[f] : no_bearings);
    reported += static_cast<std::int64_t>(out.size());
    bearing_updates += tracker.stats().bearing_updates - before;
    benchmark::DoNotOptimize(out.data());
    ++f;
  }
  state.counters["tracks_per_frame"] =
      benchmark::Counter(static_cast<double>(reported), benchmark::Counter::kAvgIterations);
  if (bearing_updates > 0)
    state.counters["bearing_updates_per_frame"] = benchmark::Counter(
        static_cast<double>(bearing_updates), benchmark::Counter::kAvgIterations);
}

void BM_TrackerUpdate(benchmark::State& state) {
  RunUpdates(state, Stream(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_TrackerUpdate)->Arg(10)->Arg(50)->Arg(100)->Unit(benchmark::kMicrosecond);

// The same with single-view updates: in each frame a fifth of the points
// (after the warm-up) are replaced by their bearing from the observer, and
// four clutter bearings are added (docs/tracking.md, "Single-view
// (bearing-only) updates").
void BM_TrackerUpdateWithBearings(benchmark::State& state) {
  const std::vector<SyntheticFrame> frames = Stream(static_cast<int>(state.range(0)));
  const Eigen::Vector3d observer = SyntheticStreamOptions().observer;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto bearing = [&](const Eigen::Vector3d& direction) {
    BearingObservation b;
    b.camera = 0;
    b.origin = observer;
    b.direction = direction.normalized();
    b.covariance = 1e-6 * (Eigen::Matrix3d::Identity() - b.direction * b.direction.transpose());
    return b;
  };
  std::vector<std::vector<LocalizedPoint>> points(frames.size());
  std::vector<std::vector<BearingObservation>> bearings(frames.size());
  for (size_t f = 0; f < frames.size(); ++f) {
    for (size_t j = 0; j < frames[f].points.size(); ++j) {
      const LocalizedPoint& p = frames[f].points[j];
      if (j % 5 != f % 5)
        points[f].push_back(p);
      else
        bearings[f].push_back(bearing(p.position_in_world - observer));
    }
    for (int k = 0; k < 4; ++k)
      bearings[f].push_back(bearing(Eigen::Vector3d(u(rng), u(rng), 0.2 + std::abs(u(rng)))));
  }
  RunUpdates(state, frames, &points, &bearings);
}
BENCHMARK(BM_TrackerUpdateWithBearings)->Arg(50)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace skywatch

BENCHMARK_MAIN();
