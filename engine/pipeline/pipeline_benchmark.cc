// The pipeline machinery itself with trivial stages: how many frame sets per
// second it moves, and its overhead per set, for N cameras x S x S Mono8.
// The sources copy a prepared image per frame (as AravisSource copies out
// of the driver's buffer); detection touches one pixel; fusion and sink do
// nothing. Block policies everywhere, so every set is counted.
//
//   pipeline_benchmark --benchmark_filter=Machinery
#include <benchmark/benchmark.h>

#include <atomic>
#include <thread>

#include "engine/core/clock.h"
#include "engine/pipeline/pipeline.h"

namespace skywatch {
namespace {

struct Det {
  int value = 0;
};

void BM_PipelineMachinery(benchmark::State& state) {
  const int cameras = static_cast<int>(state.range(0));
  const int size = static_cast<int>(state.range(1));
  const int sets_per_run = static_cast<int>(state.range(2));
  const cv::Mat pattern(size, size, CV_8UC1, cv::Scalar(17));
  double latency_p99 = 0, latency_mean = 0, total_sets = 0, total_s = 0;
  for (auto _ : state) {
    std::vector<std::unique_ptr<FrameSource>> sources;
    for (int c = 0; c < cameras; ++c) {
      auto next = std::make_shared<std::int64_t>(0);
      sources.push_back(std::make_unique<CallbackSource>(
          [next, &pattern, sets_per_run](std::chrono::milliseconds) {
            if (*next >= sets_per_run) return GrabResult::End();
            Frame f;
            f.frame_id = (*next)++;
            f.time = f.frame_id * 33'000'000;
            f.image = pattern.clone();
            return GrabResult::Of(std::move(f));
          }));
    }
    PipelineOptions o;
    o.acquisition.sync.mode = SyncMode::kFrameId;
    o.acquisition.sync.max_wait = 1'000'000'000;
    o.acquisition.capture.policy = QueuePolicy::kBlock;
    o.acquisition.set_policy = QueuePolicy::kBlock;
    std::atomic<std::int64_t> sunk{0};
    PipelineStages<Det, int> stages;
    stages.detect = [](const Frame& f) { return Det{f.image.at<std::uint8_t>(0, 0)}; };
    stages.fuse = [](const DetectedSet<Det>& s) {
      int sum = 0;
      for (const auto& d : s.detections) sum += d ? d->value : 0;
      return sum;
    };
    stages.sink = [&sunk](const DetectedSet<Det>&, int&) { ++sunk; };
    const TimeNs t0 = SteadyNowNs();
    Pipeline<Det, int> pipeline(std::move(sources), o, stages);
    pipeline.Start();
    pipeline.Wait();
    const TimeNs t1 = SteadyNowNs();
    const PipelineStats stats = pipeline.Stats();
    if (sunk.load() != sets_per_run || stats.partial_sets != 0) {
      state.SkipWithError("frame sets lost or partial");
      return;
    }
    total_sets += static_cast<double>(sunk.load());
    total_s += static_cast<double>(t1 - t0) * 1e-9;
    latency_p99 = std::max(latency_p99, stats.latency.p99_ms);
    latency_mean += stats.latency.mean_ms;
  }
  state.counters["sets_per_s"] = total_sets / total_s;
  state.counters["overhead_ms_per_set"] = 1e3 * total_s / total_sets;
  state.counters["latency_mean_ms"] = latency_mean / static_cast<double>(state.iterations());
  state.counters["latency_p99_ms"] = latency_p99;
  state.counters["MB_per_s"] =
      total_sets * cameras * static_cast<double>(size) * size / total_s / 1e6;
}
BENCHMARK(BM_PipelineMachinery)
    ->ArgNames({"cameras", "size", "sets"})
    ->Args({4, 1024, 300})
    ->Args({4, 256, 1000})
    ->Args({1, 1024, 300})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// Real-time shape: cameras paced at `fps` with the live policies (capture and
// frame sets drop the oldest), trivial stages. Reports the latency from the
// first frame's arrival to the end of the sink, and the sets delivered.
void BM_PipelineLiveLatency(benchmark::State& state) {
  const int cameras = static_cast<int>(state.range(0));
  const int size = static_cast<int>(state.range(1));
  const double fps = static_cast<double>(state.range(2));
  const int frames = static_cast<int>(state.range(3));
  const cv::Mat pattern(size, size, CV_8UC1, cv::Scalar(17));
  PipelineStats last;
  for (auto _ : state) {
    std::vector<std::unique_ptr<FrameSource>> sources;
    const TimeNs t0 = SteadyNowNs() + 50'000'000;
    const TimeNs period = static_cast<TimeNs>(1e9 / fps);
    for (int c = 0; c < cameras; ++c) {
      auto next = std::make_shared<std::int64_t>(0);
      sources.push_back(std::make_unique<CallbackSource>(
          [next, &pattern, frames, t0, period](std::chrono::milliseconds) {
            if (*next >= frames) return GrabResult::End();
            // A shared trigger: frame k is exposed at t0 + k * period.
            const TimeNs due = t0 + *next * period;
            const TimeNs now = SteadyNowNs();
            if (due > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
            Frame f;
            f.frame_id = (*next)++;
            f.time = f.frame_id * period;
            f.image = pattern.clone();
            return GrabResult::Of(std::move(f));
          }));
    }
    PipelineOptions o;
    o.acquisition.sync.mode = SyncMode::kFrameId;
    PipelineStages<Det, int> stages;
    stages.detect = [](const Frame& f) { return Det{f.image.at<std::uint8_t>(0, 0)}; };
    stages.fuse = [](const DetectedSet<Det>& s) { return s.frames.Count(); };
    stages.sink = [](const DetectedSet<Det>&, int&) {};
    Pipeline<Det, int> pipeline(std::move(sources), o, stages);
    pipeline.Start();
    pipeline.Wait();
    last = pipeline.Stats();
  }
  state.counters["sets"] = static_cast<double>(last.frame_sets);
  state.counters["complete"] = static_cast<double>(last.complete_sets);
  state.counters["dropped"] = static_cast<double>(last.dropped_sets);
  state.counters["sets_per_s"] = last.frame_sets_per_s;
  state.counters["latency_mean_ms"] = last.latency.mean_ms;
  state.counters["latency_p99_ms"] = last.latency.p99_ms;
  state.counters["sync_wait_p99_ms"] = last.stages[static_cast<size_t>(cameras)].timing.p99_ms;
}
BENCHMARK(BM_PipelineLiveLatency)
    ->ArgNames({"cameras", "size", "fps", "frames"})
    ->Args({4, 1024, 30, 150})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

// The bounded queue alone: push + pop of a small item across two threads.
void BM_BoundedQueueHandoff(benchmark::State& state) {
  const QueuePolicy policy = state.range(0) ? QueuePolicy::kBlock : QueuePolicy::kDropOldest;
  for (auto _ : state) {
    BoundedQueue<int> q(8, policy);
    constexpr int kItems = 100000;
    std::thread consumer([&] {
      while (q.Pop()) {
      }
    });
    for (int i = 0; i < kItems; ++i) q.Push(i);
    q.Close();
    consumer.join();
    state.counters["ns_per_item"] = benchmark::Counter(
        kItems, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  }
}
BENCHMARK(BM_BoundedQueueHandoff)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace skywatch

BENCHMARK_MAIN();
