// The evidence path outside alerts (issue 25: <= 1 ms a frame set at 4 x 1 MP):
// each camera's frame into its ring (one copy into a reused slot), plus the
// tracks' boxes from a CandidateUpdate. Prints the ring memory per camera.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "engine/evidence/evidence_recorder.h"

namespace skywatch::evidence {
namespace {

void BM_FrameSetIntoRings(benchmark::State& state) {
  const int cameras = 4;
  events::EventBus bus;
  EvidenceOptions o;  // 12 s at 10 fps per camera
  std::vector<CameraId> ids;
  for (int c = 0; c < cameras; ++c) ids.push_back("cam" + std::to_string(c + 1));
  EvidenceRecorder recorder(bus, ids, o);
  std::vector<cv::Mat> images;
  for (int c = 0; c < cameras; ++c) {
    images.emplace_back(1024, 1024, CV_8UC1);
    cv::randu(images.back(), 0, 255);
  }
  events::CandidateUpdate update;
  for (const auto& id : ids) update.cameras.push_back({id, {{500, 500, 12, 12, 1, 0, 3}}});
  // Every pushed frame is kept (0.1 s apart = the ring's 10 fps): the worst case.
  double t = 0;
  for (auto _ : state) {
    t += 0.1;
    for (int c = 0; c < cameras; ++c) recorder.AddFrame(c, t, 0, images[c]);
    update.t = t;
    bus.Publish(update);
  }
  const EvidenceStats stats = recorder.Stats();
  state.counters["ring_MB_per_camera"] = static_cast<double>(stats.ring_bytes[0]) / (1 << 20);
  state.counters["ring_frames"] = static_cast<double>(stats.ring_frames[0]);
}
BENCHMARK(BM_FrameSetIntoRings)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
}  // namespace skywatch::evidence

BENCHMARK_MAIN();
