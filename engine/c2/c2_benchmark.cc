// Encoding one frame set of 50 tracks for the three C2 outputs (issue 19:
// at most 0.2 ms a frame set). Run: build/dev/engine/c2/c2_benchmark
#include <benchmark/benchmark.h>

#include "engine/c2/c2_encoder.h"
#include "engine/c2/c2_stream.h"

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

// The live path (serve's output threads): the three outputs' C2Streams,
// SAPIENT a registered session, at 25 frame sets a second. Per frame set the
// CoT events, the CAT062 block and SAPIENT's DetectionReports, plus its
// heartbeat when due (every second: once in 25 sets) with four cameras.
void BM_LiveStreamsFiftyTracks(benchmark::State& state) {
  C2Options o;
  o.sapient.node_id = "3f2c6a1e-8b7d-4c2a-9e10-5b6f7a8c9d01";
  o.sapient.heartbeat_s = 1;
  o.sapient.cameras = {"cam1", "cam2", "cam3", "cam4"};
  const GeodeticPoint site{51.1789, -1.8262, 100.0};
  const UtcNs epoch = *ParseUtcIso8601("2026-06-01T12:00:00Z");
  std::vector<std::unique_ptr<C2Stream>> streams;
  for (C2Format f : {C2Format::kCot, C2Format::kSapient, C2Format::kAsterix})
    streams.push_back(MakeC2Stream(f, o, site, epoch));
  C2Stream& sapient = *streams[1];
  sapient.OnConnected(epoch);
  // The peer's RegistrationAck {acceptance: true}: field 5 (length 2) holding field 1 = 1.
  const std::string ack("\x2a\x02\x08\x01", 4);
  sapient.OnReceived(FrameSapientMessage(ack), epoch);
  if (!sapient.ready()) state.SkipWithError("the session did not register");
  const std::vector<C2CameraHealth> cameras = {
      {"cam1", "ok"}, {"cam2", "ok"}, {"cam3", "ok"}, {"cam4", "offline"}};
  C2Frame f = FiftyTracks();
  std::size_t bytes = 0;
  for (auto _ : state) {
    const UtcNs now = UtcAt(epoch, f.t);
    for (auto& s : streams) {
      for (const std::string& m : s->OnTick(now, cameras)) bytes += m.size();
      for (const std::string& m : s->OnFrame(f)) bytes += m.size();
    }
    ++f.frame;
    f.t += 0.04;
  }
  state.counters["bytes_per_set"] =
      benchmark::Counter(static_cast<double>(bytes) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_LiveStreamsFiftyTracks)->Unit(benchmark::kMicrosecond);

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
