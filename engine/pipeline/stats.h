#pragma once
// Timing and health statistics of the pipeline. Every recorder is
// thread-safe: stages record from their own threads, and Snapshot() may be
// called from any other thread (the server exposes it, `skywatch bench`
// prints it). Plain values: no JSON here (the engine knows none).
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "engine/core/types.h"

namespace skywatch {

// One recorded sample: its number since the start (0-based), when it ended
// (steady clock) and how long it took.
struct TimedSample {
  std::int64_t index = 0;
  TimeNs end = 0;
  double ms = 0;
};

struct TimingSummary {
  std::int64_t count = 0;  // samples since the start
  double mean_ms = 0;      // over all samples
  double p50_ms = 0;       // over the last `window` samples
  double p99_ms = 0;       // over the last `window` samples
  double max_ms = 0;       // over the last `window` samples
  double rate_hz = 0;      // samples per second over the last `window` samples
  double cpu_mean_ms = 0;  // thread CPU time per sample, over the samples that carry one
  // The kSlowest slowest samples of the window, slowest first: where a p99
  // comes from (the start or the steady state).
  static constexpr int kSlowest = 5;
  std::vector<TimedSample> slowest;
};

// Durations of one stage (or latencies): running mean over everything, p50, p99
// and rate over a sliding window of the most recent samples.
class TimingRecorder {
 public:
  explicit TimingRecorder(int window = 1024);
  // `duration` of one item that finished at `end` (steady clock).
  void Record(TimeNs duration, TimeNs end);
  // The same with the CPU time the stage's thread spent on the item.
  void Record(TimeNs duration, TimeNs end, TimeNs cpu);
  TimingSummary Summary() const;
  void Reset();

 private:
  mutable std::mutex mutex_;
  std::vector<TimeNs> durations_;
  std::vector<TimeNs> ends_;
  int next_ = 0;
  int filled_ = 0;
  std::int64_t count_ = 0;
  double sum_ms_ = 0;
  std::int64_t cpu_count_ = 0;
  double cpu_sum_ms_ = 0;
};

// One stage of the pipeline in the snapshot (like the seed's Table 3).
struct StageStats {
  std::string name;      // "capture", "sync", "detect[cam1]", "fusion", "sink"
  TimingSummary timing;  // processing time per item (capture: inter-frame period not timed)
  std::int64_t drops = 0;
  int queue_depth = 0;  // items waiting in the stage's input queue
  int queue_capacity = 0;
  std::string queue_policy;  // "drop_oldest" / "block"
  std::int64_t errors = 0;   // exceptions thrown by the stage function
};

enum class CameraState { kStarting, kUp, kDown, kEnded };
const char* CameraStateName(CameraState state);  // "starting", "ok", "offline", "ended"

struct CameraHealthStats {
  std::string name;  // the source's Describe()
  CameraState state = CameraState::kStarting;
  double fps = 0;                  // frames delivered per second (recent window)
  std::int64_t frames = 0;         // delivered to the synchroniser's queue
  std::int64_t drops = 0;          // evicted from the capture queue (kDropOldest)
  std::int64_t late = 0;           // arrived after their frame set had left
  std::int64_t missing = 0;        // frame sets emitted without this camera
  std::int64_t source_errors = 0;  // decode failures, incomplete buffers (source's count)
  std::int64_t faults = 0;         // times marked down (stall, exception, open failure)
  std::int64_t reopen_attempts = 0;
  double last_frame_age_s = -1;  // -1 before the first frame
  std::string last_error;
};

struct PipelineStats {
  double uptime_s = 0;
  std::int64_t frame_sets = 0;     // delivered to the sink
  std::int64_t complete_sets = 0;  // emitted by the synchroniser with every active camera
  std::int64_t partial_sets = 0;   // emitted without some camera that was not down
  std::int64_t dropped_sets = 0;   // evicted between the synchroniser and detection
  double frame_sets_per_s = 0;     // at the sink, recent window
  TimingSummary latency;           // first frame's arrival -> sink done, per frame set
  std::vector<StageStats> stages;
  std::vector<CameraHealthStats> cameras;
};

// A fixed-width text table of the snapshot (for logs and `skywatch bench`).
std::string FormatStats(const PipelineStats& stats);

}  // namespace skywatch
