// The planner's speed (issue 26: a 200 x 200 x 4 slice plan of 8 cameras in
// <= 1 s), and the suggestion's on the demo layout.
#include <benchmark/benchmark.h>

#include <cmath>

#include "engine/planning/suggestion.h"
#include "engine/sim/presets.h"
#include "engine/sim/scenario.h"

namespace skywatch::planning {
namespace {

// Eight of the demo's 160-degree lenses on a 25 m ring, tilted 10 degrees out.
std::vector<PlannedCamera> Ring(int n) {
  const Camera lens = sim::PresetScenario("demo").rig.cameras[0].camera;
  std::vector<PlannedCamera> cameras;
  for (int i = 0; i < n; ++i) {
    const double azimuth = 360.0 * i / n;
    const double a = azimuth * M_PI / 180.0;
    cameras.push_back(
        MakePlannedCamera(lens, Rigid3d{sim::LookUpRotation(10, azimuth, 0),
                                        Eigen::Vector3d(25 * std::sin(a), 25 * std::cos(a), 0)}));
  }
  return cameras;
}

void BM_Plan200x200x4Slices8Cameras(benchmark::State& state) {
  const auto cameras = Ring(8);
  PlanOptions options;
  options.grid = 200;
  for (auto _ : state) benchmark::DoNotOptimize(MakePlan(cameras, options));
}
BENCHMARK(BM_Plan200x200x4Slices8Cameras)->Unit(benchmark::kMillisecond);

void BM_SuggestionDemoLayout(benchmark::State& state) {
  const auto cameras = PlannedCameras(sim::PresetScenario("demo").rig);
  PlanOptions options;
  options.grid = 100;
  const Plan plan = MakePlan(cameras, options);
  for (auto _ : state) benchmark::DoNotOptimize(SuggestCamera(cameras, plan, SuggestionOptions()));
}
BENCHMARK(BM_SuggestionDemoLayout)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skywatch::planning

BENCHMARK_MAIN();
