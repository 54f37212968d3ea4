// The detection stage against OpenCV's background subtractors, side by side
// in one run, one thread (cv::setNumThreads(1)), 1024x1024 mono frames
// rendered by the simulator (engine/sim, preset "swarm"); BM_Detector and
// BM_VibeModel also at 2448x2048 (a 5 MP GigE sensor, as `skywatch bench
// --size 2448x2048` renders it).
//
//   detection_benchmark [--benchmark_filter=...]
//
// "Detector" is the full stage (ViBe + mask + median + components + region
// merging + candidates + temporal filter); "VibeModel" only the background
// model; the OpenCV entries are only their background model's apply(), i.e.
// less work than ours.
#include <benchmark/benchmark.h>

#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>
#include <optional>
#include <random>
#include <vector>

#include "engine/camera/rig.h"
#include "engine/detection/detector.h"
#include "engine/detection/vibe.h"
#include "engine/sim/presets.h"
#include "engine/sim/simulator.h"

#ifdef SKYWATCH_HAVE_BGSEGM
#include <opencv2/bgsegm.hpp>
#endif

namespace skywatch {
namespace {

constexpr int kFrames = 48;
constexpr int kLargeFrames = 16;

// Camera 1 of the simulator's "swarm" preset (1024x1024 mono fisheye, five
// UAVs, sensor noise), rendered once; large = 1: the same camera as a
// 2448x2048 sensor (focal lengths and cy scaled with the height, cx with the
// width, as `skywatch bench --size` does), kLargeFrames frames.
std::vector<cv::Mat> Render(bool large) {
  sim::Scenario scenario = sim::PresetScenario("swarm");
  const int width = large ? 2448 : 1024, height = large ? 2048 : 1024;
  if (large) {
    for (RigCamera& cam : scenario.rig.cameras) {
      const Camera& c = cam.camera;
      const double sx = static_cast<double>(width) / c.width();
      const double sy = static_cast<double>(height) / c.height();
      std::vector<double> params = c.params();
      params[0] *= sy;  // fx
      params[1] *= sy;  // fy
      params[2] *= sx;  // cx
      params[3] *= sy;  // cy
      cam.camera = Camera(c.model(), width, height, params, c.fov_deg());
    }
  }
  sim::Simulator simulator(scenario, 1);
  std::vector<cv::Mat> out, images;
  for (int i = 0; i < (large ? kLargeFrames : kFrames); ++i) {
    simulator.Render(&images);
    cv::Mat grey = images.at(0);
    if (grey.channels() == 3) cv::cvtColor(grey, grey, cv::COLOR_BGR2GRAY);
    CV_Assert(grey.cols == width && grey.rows == height && grey.type() == CV_8UC1);
    out.push_back(grey.clone());
  }
  return out;
}

const std::vector<cv::Mat>& Frames(bool large = false) {
  static const std::vector<cv::Mat> frames = Render(false);
  if (!large) return frames;
  static const std::vector<cv::Mat> large_frames = Render(true);
  return large_frames;
}

void SetCounters(benchmark::State& state) {
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// The detector and model cases: range(0) = 1 the per-pixel adaptive radius
// (VibeOptions::adaptive_radius), range(1) = 1 2448x2048 frames (else
// 1024x1024).
void FixedAndAdaptiveAtBothSizes(benchmark::internal::Benchmark* b) {
  b->Args({0, 0})->Args({1, 0})->Args({0, 1})->Args({1, 1});
  b->Unit(benchmark::kMillisecond)->MinTime(1.0);
}

void BM_Detector(benchmark::State& state) {
  const auto& frames = Frames(state.range(1) != 0);
  DetectorOptions options;
  options.vibe.adaptive_radius = state.range(0) != 0;
  Detector detector(options);
  detector.Process(frames[0]);
  std::size_t i = 1;
  std::size_t candidates = 0;
  for (auto _ : state) {
    candidates += detector.Process(frames[i]).size();
    i = i + 1 < frames.size() ? i + 1 : 1;
  }
  benchmark::DoNotOptimize(candidates);
  SetCounters(state);
  state.counters["cand/frame"] = static_cast<double>(candidates) / state.iterations();
  // Re-initialisations (global change, too many components) a frame: each
  // costs a model initialisation, so a rate above 0 is not the steady state.
  state.counters["reinit/frame"] =
      static_cast<double>(detector.stats().reinitializations) / state.iterations();
}
BENCHMARK(BM_Detector)->Apply(FixedAndAdaptiveAtBothSizes);

// The first frame of a camera: a new Detector's Process (the background
// model's initialisation, its start-up bootstrap and the temporal filter's
// first observations). range(0) = 1: adaptive radius.
void BM_DetectorStart(benchmark::State& state) {
  const auto& frames = Frames();
  DetectorOptions options;
  options.vibe.adaptive_radius = state.range(0) != 0;
  for (auto _ : state) {
    Detector detector(options);
    benchmark::DoNotOptimize(detector.Process(frames[0]));
  }
  SetCounters(state);
}
BENCHMARK(BM_DetectorStart)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// Frame k (range(0)) of a new camera at 2448x2048 (range(1) = 1: adaptive
// radius): frames 0..k-1 untimed, then frame k timed. Where the start-up's
// cost lies after the model's initialisation (the bootstrap's frames).
void BM_DetectorFrameAfterStart(benchmark::State& state) {
  const auto& frames = Frames(true);
  const auto k = static_cast<std::size_t>(state.range(0));
  DetectorOptions options;
  options.vibe.adaptive_radius = state.range(1) != 0;
  std::optional<Detector> detector;
  for (auto _ : state) {
    state.PauseTiming();
    detector.emplace(options);  // the last one's release (~100 MB) untimed too
    for (std::size_t i = 0; i < k; ++i) detector->Process(frames[i % frames.size()]);
    state.ResumeTiming();
    benchmark::DoNotOptimize(detector->Process(frames[k % frames.size()]));
  }
}
// Frames 1 and 4 (bootstrap), 8 (its last: re-initialises the bootstrapped
// pixels, VibeOptions::bootstrap_frames), 9 and 15 (after it).
BENCHMARK(BM_DetectorFrameAfterStart)
    ->ArgsProduct({{1, 4, 8, 9, 15}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

// range(0) = 1: the per-pixel adaptive radius; range(1) = 1: 2448x2048.
void BM_VibeModel(benchmark::State& state) {
  const auto& frames = Frames(state.range(1) != 0);
  VibeOptions options;
  options.adaptive_radius = state.range(0) != 0;
  Vibe vibe(options);
  vibe.Initialize(frames[0]);
  std::size_t i = 1;
  for (auto _ : state) {
    vibe.Apply(frames[i]);
    i = i + 1 < frames.size() ? i + 1 : 1;
  }
  SetCounters(state);
}
BENCHMARK(BM_VibeModel)->Apply(FixedAndAdaptiveAtBothSizes);

void RunSubtractor(benchmark::State& state, cv::Ptr<cv::BackgroundSubtractor> subtractor) {
  const auto& frames = Frames();
  cv::Mat fg;
  // Let the model settle before timing.
  for (int k = 0; k < 5; ++k) subtractor->apply(frames[k], fg);
  std::size_t i = 5;
  for (auto _ : state) {
    subtractor->apply(frames[i], fg);
    i = (i + 1) % frames.size();
  }
  SetCounters(state);
}

void BM_OpenCV_MOG2(benchmark::State& state) {
  RunSubtractor(state, cv::createBackgroundSubtractorMOG2(500, 16, false));
}
BENCHMARK(BM_OpenCV_MOG2)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_OpenCV_KNN(benchmark::State& state) {
  RunSubtractor(state, cv::createBackgroundSubtractorKNN(500, 400, false));
}
BENCHMARK(BM_OpenCV_KNN)->Unit(benchmark::kMillisecond)->MinTime(1.0);

#ifdef SKYWATCH_HAVE_BGSEGM
void BM_OpenCV_GSOC(benchmark::State& state) {
  RunSubtractor(state, cv::bgsegm::createBackgroundSubtractorGSOC());
}
BENCHMARK(BM_OpenCV_GSOC)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_OpenCV_LSBP(benchmark::State& state) {
  RunSubtractor(state, cv::bgsegm::createBackgroundSubtractorLSBP());
}
BENCHMARK(BM_OpenCV_LSBP)->Unit(benchmark::kMillisecond)->MinTime(1.0);
#endif

}  // namespace
}  // namespace skywatch

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one thread for everybody
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
