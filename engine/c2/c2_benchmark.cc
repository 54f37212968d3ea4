// Encoding one frame set of 50 tracks for the three C2 outputs (issue 19:
// at most 0.2 ms a frame set). Run: build/dev/engine/c2/c2_benchmark
#include <benchmark/benchmark.h>

#include "engine/c2/c2_encoder.h"

namespace skywatch::c2 {
namespace {

C2Frame FiftyTracks() {
  C2Frame f{100, 4.0, {}};
  for (int i = 0; i < 50; ++i) {
    C2Track t;
    t.id = i + 1;
    t.position = {-400.0 + 16 * i, 300.0 - 9 * i, 40.0 + i};
    t.velocity = {5.0, -2.0 + 0.1 * i, 0.5};
    Eigen::Matrix3d c = Eigen::Matrix3d::Identity() * 0.25;
    c(2, 2) = 1.0;
    t.covariance = c;
    t.target_class = TargetClass::kDrone;
    t.class_score = 0.8;
    f.tracks.push_back(t);
  }
  return f;
}

void BM_EncodeFiftyTracksAllOutputs(benchmark::State& state) {
  C2Options o;
  o.sapient.node_id = "3f2c6a1e-8b7d-4c2a-9e10-5b6f7a8c9d01";
  const GeodeticPoint site{51.1789, -1.8262, 100.0};
  const UtcNs epoch = *ParseUtcIso8601("2026-06-01T12:00:00Z");
  C2Encoder cot(C2Format::kCot, o, site, epoch), sapient(C2Format::kSapient, o, site, epoch),
      asterix(C2Format::kAsterix, o, site, epoch);
  C2Frame f = FiftyTracks();
  std::size_t bytes = 0;
  for (auto _ : state) {
    for (C2Encoder* e : {&cot, &sapient, &asterix}) {
      for (const std::string& m : e->Encode(f)) bytes += m.size();
    }
    ++f.frame;
    f.t += 0.04;
  }
  state.counters["bytes_per_set"] =
      benchmark::Counter(static_cast<double>(bytes) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_EncodeFiftyTracksAllOutputs)->Unit(benchmark::kMicrosecond);

// One format alone: 0 CoT, 1 SAPIENT, 2 ASTERIX.
void BM_EncodeFiftyTracks(benchmark::State& state) {
  C2Options o;
  o.sapient.node_id = "3f2c6a1e-8b7d-4c2a-9e10-5b6f7a8c9d01";
  const auto format = static_cast<C2Format>(state.range(0));
  C2Encoder e(format, o, {51.1789, -1.8262, 100.0}, *ParseUtcIso8601("2026-06-01T12:00:00Z"));
  C2Frame f = FiftyTracks();
  for (auto _ : state) {
    benchmark::DoNotOptimize(e.Encode(f));
    ++f.frame;
  }
  state.SetLabel(C2FormatName(format));
}
BENCHMARK(BM_EncodeFiftyTracks)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace skywatch::c2

BENCHMARK_MAIN();
