// Speed targets of issue 7: spot centre <= 20 us per spot; 4 cameras x 2000
// spots self-calibrate in < 2 s.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "engine/calibration/extrinsic_calibration.h"
#include "engine/calibration/spot_extractor.h"
#include "engine/calibration/synthetic_flight.h"

namespace skywatch {
namespace {

cv::Mat SpotImage(int size, double sigma, double snr, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 200.0 / snr);
  cv::Mat img(size, size, CV_8U);
  const double c = size / 2 + 0.3;
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const double r2 = (x - c) * (x - c) + (y - c + 0.2) * (y - c + 0.2);
      const double v = 20 + 200 * std::exp(-0.5 * r2 / (sigma * sigma)) + g(rng);
      img.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(v);
    }
  }
  return img;
}

void BM_SpotCentre(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  const cv::Mat img = SpotImage(size, size / 10.0, 25, 1);
  for (auto _ : state) {
    auto c = LocateSpotCentre(img, cv::Rect(0, 0, size, size));
    benchmark::DoNotOptimize(c);
  }
  state.SetLabel("ROI " + std::to_string(size) + "x" + std::to_string(size));
}
BENCHMARK(BM_SpotCentre)->Arg(15)->Arg(25)->Arg(41)->Unit(benchmark::kMicrosecond);

void BM_SpotExtractorFrame(benchmark::State& state) {
  cv::Mat frame(1024, 1024, CV_8U, cv::Scalar(15));
  cv::Mat spot = SpotImage(25, 2.0, 25, 2);
  spot.copyTo(frame(cv::Rect(500, 300, 25, 25)));
  SpotExtractor extractor;
  for (auto _ : state) {
    auto s = extractor.Process(frame);
    benchmark::DoNotOptimize(s);
  }
  state.SetLabel("1024x1024 8-bit frame, one lamp");
}
BENCHMARK(BM_SpotExtractorFrame)->Unit(benchmark::kMillisecond);

void BM_CalibrateExtrinsics(benchmark::State& state) {
  SyntheticFlightOptions so;
  so.num_cameras = static_cast<int>(state.range(0));
  so.num_frames = 2000;
  so.seed = 3;
  const SyntheticFlight flight = MakeSyntheticFlight(so);
  for (auto _ : state) {
    auto r = CalibrateExtrinsics(flight.intrinsics, flight.spots, flight.baselines);
    benchmark::DoNotOptimize(r);
  }
  state.SetLabel(std::to_string(so.num_cameras) + " cameras x " + std::to_string(so.num_frames) +
                 " frames, " + std::to_string(flight.spots.size()) + " spots");
}
BENCHMARK(BM_CalibrateExtrinsics)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skywatch

BENCHMARK_MAIN();
