// Cost of classification per camera and frame at 1 MP (issue 18: <= 0.5 ms):
// CameraClassifier::Process on a 1024x1024 frame with N candidates on N live
// tracklets (patch measurement, sliding-window features, model, evidence).
//
//   classification_benchmark [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "engine/classification/classifier.h"

namespace skywatch {
namespace {

constexpr int kSize = 1024;
constexpr int kFrames = 32;

ClassifierModel BenchModel() {
  ClassifierModel m;
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (auto& lm : m.modality) {
    lm.trained = true;
    for (int j = 0; j < kNumFeatures; ++j) {
      lm.mean[j] = 0;
      lm.scale[j] = 1;
    }
    for (auto& w : lm.weights)
      for (double& v : w) v = 0.1 * g(rng);
  }
  return m;
}

// range(0) candidates of size 3-40 px moving over a noisy mono sky.
void BM_CameraClassifier(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::mt19937 rng(1);
  std::vector<cv::Mat> frames;
  std::vector<std::vector<Candidate>> candidates;
  for (int f = 0; f < kFrames; ++f) {
    cv::Mat img(kSize, kSize, CV_8UC1);
    cv::randn(img, cv::Scalar(120), cv::Scalar(3));
    std::vector<Candidate> cs;
    for (int i = 0; i < n; ++i) {
      Candidate c;
      const double size = 3 + (37.0 * i) / std::max(1, n - 1);
      c.x = 60 + 90 * i + 2.0 * f;
      c.y = 100 + 80 * i + 20 * std::sin(0.2 * f + i);
      c.w = size;
      c.h = 0.7 * size;
      c.area = static_cast<int>(0.5 * c.w * c.h) + 1;
      c.score = 8;
      c.tracklet = i;
      cv::ellipse(img, cv::Point(static_cast<int>(c.x), static_cast<int>(c.y)),
                  cv::Size(static_cast<int>(c.w / 2), static_cast<int>(c.h / 2)), 0, 0, 360,
                  cv::Scalar(60), -1);
      cs.push_back(c);
    }
    frames.push_back(img);
    candidates.push_back(cs);
  }
  ClassifierOptions options;
  options.modality = ClassifierOptions::ModalityChoice::kThermal;
  CameraClassifier classifier(BenchModel(), options);
  // Warm up the tracklets' windows.
  for (int f = 0; f < kFrames; ++f) classifier.Process(frames[f], candidates[f]);
  int f = 0;
  std::size_t drones = 0;
  for (auto _ : state) {
    const auto out = classifier.Process(frames[f], candidates[f]);
    for (const auto& c : out) drones += c.target_class == TargetClass::kDrone ? 1 : 0;
    f = (f + 1) % kFrames;
  }
  benchmark::DoNotOptimize(drones);
  state.counters["candidates"] = n;
}
BENCHMARK(BM_CameraClassifier)->Arg(1)->Arg(5)->Arg(10)->Arg(20)->Unit(benchmark::kMicrosecond);

// A BGR frame: the grey conversion of the whole frame is part of the cost.
void BM_CameraClassifierBgr(benchmark::State& state) {
  cv::Mat img(kSize, kSize, CV_8UC3);
  cv::randn(img, cv::Scalar(200, 150, 100), cv::Scalar(3, 3, 3));
  std::vector<Candidate> cs;
  for (int i = 0; i < 5; ++i) {
    Candidate c;
    c.x = 100 + 150 * i;
    c.y = 300;
    c.w = c.h = 10;
    c.area = 50;
    c.score = 8;
    c.tracklet = i;
    cs.push_back(c);
  }
  CameraClassifier classifier(BenchModel());
  for (auto _ : state) benchmark::DoNotOptimize(classifier.Process(img, cs));
}
BENCHMARK(BM_CameraClassifierBgr)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace skywatch

BENCHMARK_MAIN();
