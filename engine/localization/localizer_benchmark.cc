// Association + localisation of one frame set: 10 targets seen by 4 fisheye
// cameras, 5 clutter candidates per camera (issue 5 target: <= 1 ms).
#include <benchmark/benchmark.h>

#include <random>

#include "engine/localization/localizer.h"
#include "engine/localization/testing/synthetic_scene.h"

namespace skywatch {
namespace {

void BM_Localize(benchmark::State& state) {
  testing::SyntheticRigOptions rig_options;
  rig_options.num_cameras = static_cast<int>(state.range(0));
  const Rig rig = testing::MakeFisheyeRig(rig_options, 1);
  testing::SyntheticSceneOptions scene;
  scene.min_targets = scene.max_targets = static_cast<int>(state.range(1));
  scene.clutter_per_camera = 5;
  std::mt19937_64 rng(2);
  std::vector<FrameCandidates> frames;
  for (int i = 0; i < 64; ++i) frames.push_back(testing::MakeFrame(rig, scene, &rng).candidates);
  const Localizer localizer(rig);
  std::size_t i = 0, points = 0;
  for (auto _ : state) {
    const auto result = localizer.Localize(frames[i++ % frames.size()]);
    points += result.size();
    benchmark::DoNotOptimize(result.data());
  }
  state.counters["points_per_frame"] =
      static_cast<double>(points) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_Localize)->Args({4, 10})->Args({2, 10})->Args({8, 10})->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace skywatch

BENCHMARK_MAIN();
