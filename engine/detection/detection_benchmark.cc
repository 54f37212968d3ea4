// The detection stage against OpenCV's background subtractors, side by side
// in one run, one thread (cv::setNumThreads(1)), 1024x1024 mono frames: a
// synthetic sky (gradient + sensor noise) with a few small dark drones moving
// across it. The frames are generated here (no dependency on engine/sim).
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
#include <random>
#include <vector>

#include "engine/detection/detector.h"
#include "engine/detection/vibe.h"

#ifdef SKYWATCH_HAVE_BGSEGM
#include <opencv2/bgsegm.hpp>
#endif

namespace skywatch {
namespace {

constexpr int kSize = 1024;
constexpr int kFrames = 48;

const std::vector<cv::Mat>& Frames() {
  static const std::vector<cv::Mat> frames = [] {
    std::mt19937 rng(42);
    std::normal_distribution<float> noise(0.f, 2.5f);
    cv::Mat sky(kSize, kSize, CV_32FC1);
    for (int y = 0; y < kSize; ++y) {
      for (int x = 0; x < kSize; ++x) sky.at<float>(y, x) = 150.f + 0.05f * y + 0.01f * x;
    }
    std::vector<cv::Mat> out;
    for (int i = 0; i < kFrames; ++i) {
      cv::Mat f = sky.clone();
      for (auto& v : cv::Mat_<float>(f)) v += noise(rng);
      for (int d = 0; d < 5; ++d) {
        const cv::Point2f p(100.f + 170.f * d + 3.f * i,
                            200.f + 120.f * d + 1.5f * i * (d % 2 ? 1 : -1));
        cv::circle(f, p, 3 + d % 3, cv::Scalar(60), cv::FILLED, cv::LINE_AA);
        for (int r = 0; r < 4; ++r) {  // rotors, separate blobs
          const cv::Point2f q = p + cv::Point2f(r % 2 ? 8.f : -8.f, r / 2 ? 8.f : -8.f);
          cv::circle(f, q, 2, cv::Scalar(90), cv::FILLED, cv::LINE_AA);
        }
      }
      cv::Mat u8;
      f.convertTo(u8, CV_8UC1);
      out.push_back(u8);
    }
    return out;
  }();
  return frames;
}

void SetCounters(benchmark::State& state) {
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Detector(benchmark::State& state) {
  const auto& frames = Frames();
  Detector detector;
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
}
BENCHMARK(BM_Detector)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_VibeModel(benchmark::State& state) {
  const auto& frames = Frames();
  Vibe vibe;
  vibe.Initialize(frames[0]);
  cv::Mat fg;
  std::size_t i = 1;
  for (auto _ : state) {
    vibe.Apply(frames[i], &fg);
    i = i + 1 < frames.size() ? i + 1 : 1;
  }
  SetCounters(state);
}
BENCHMARK(BM_VibeModel)->Unit(benchmark::kMillisecond)->MinTime(1.0);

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
