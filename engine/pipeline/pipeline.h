#pragma once
// The real-time pipeline: per-camera capture -> synchroniser -> per-camera
// detection (parallel across cameras) -> fusion (association, localisation,
// tracking) -> output sink, each stage on its own thread(s) with a bounded
// queue and an explicit policy on every edge:
//
//   capture[c] --(per camera, drop oldest)--> sync --(frame sets, drop
//   oldest)--> dispatch --(per camera, block)--> detect[c] --(block)--> fusion
//   --(block)--> sink
//
// Capture never blocks (a slow consumer costs the oldest frames, counted);
// once a frame set is taken for detection it goes all the way to the sink,
// in order. Generic over the detections D and the fusion result R, so the
// integrator plugs the real detector, localiser and tracker in a few lines
// (docs/pipeline.md):
//
//   PipelineStages<std::vector<Candidate>, TrackUpdate> stages;
//   stages.detect = [&](const Frame& f) { return detectors[f.camera].Process(f.image); };
//   stages.fuse = [&](const DetectedSet<std::vector<Candidate>>& s) { ... return update; };
//   stages.sink = [&](const DetectedSet<std::vector<Candidate>>& s, TrackUpdate& u) { ... };
//   Pipeline<std::vector<Candidate>, TrackUpdate> pipeline(std::move(sources), options, stages);
//   pipeline.Start(); ... pipeline.Stop();
//
// Threading guarantees: detect() for one camera is always called from that
// camera's own worker thread, in frame order (a stateful per-camera detector
// needs no lock); fuse() and sink() are each called from one thread, in
// frame-set order. A stage that throws is counted in its `errors`: a detect
// error leaves that camera's detections empty (nullopt) for the set, a fuse
// error skips the set, a sink error is only counted.
#include <atomic>
#include <condition_variable>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "engine/capture/frame.h"
#include "engine/core/clock.h"
#include "engine/pipeline/acquisition.h"
#include "engine/pipeline/bounded_queue.h"
#include "engine/pipeline/stats.h"

namespace skywatch {

// A frame set with the detections of every camera it holds (nullopt for the
// cameras it does not hold, or whose detection stage failed).
template <typename D>
struct DetectedSet {
  FrameSet frames;
  std::vector<std::optional<D>> detections;
};

template <typename D, typename R>
struct PipelineStages {
  std::function<D(const Frame&)> detect;
  std::function<R(const DetectedSet<D>&)> fuse;
  std::function<void(const DetectedSet<D>&, R&)> sink;  // may move the result out
};

struct PipelineOptions {
  AcquisitionOptions acquisition;
  int detect_queue_capacity = 2;  // frames per camera waiting for detection (kBlock)
  // Frame sets in flight between dispatch and fusion, besides the one fusion
  // is waiting for (kBlock). Dispatch takes the next set from the
  // synchroniser only when there is room, so it never holds a stale one.
  int fusion_queue_capacity = 4;
  int sink_queue_capacity = 8;  // results waiting for the sink
  QueuePolicy sink_policy = QueuePolicy::kBlock;
  // Live cameras: latency is bounded by design, a slow or loaded machine
  // drops frame sets instead of queueing them (docs/pipeline.md, "Queues
  // and policies", "Decisions"): capture keeps at most 2 frames per camera and the
  // synchroniser hands on only the newest set (both drop the oldest); a set
  // waits at most 100 ms for a late camera (not less: a camera whose frames
  // come consistently later than that after the others' would have every
  // frame late, docs/pipeline.md); at most 2 sets are between
  // dispatch and the end of fusion (one being detected, one queued behind
  // it), so a set starts detection at most one set's detection time after
  // it left the synchroniser.
  static PipelineOptions Live(SyncMode mode = SyncMode::kFrameId) {
    PipelineOptions o;
    o.acquisition.sync.mode = mode;
    o.acquisition.capture.queue_capacity = 2;
    o.acquisition.set_queue_capacity = 1;
    o.fusion_queue_capacity = 1;
    return o;
  }
  // Recorded footage (`skywatch track --video`): every frame is processed,
  // nothing is dropped, a set is released only when every camera has moved
  // past it or ended (no wall-clock deadline: a slow decoder never splits a
  // set), and a slow file is never taken for a dead camera.
  static PipelineOptions Offline() {
    PipelineOptions o;
    o.acquisition.sync.mode = SyncMode::kFrameId;
    o.acquisition.sync.max_wait = std::numeric_limits<TimeNs>::max() / 4;
    o.acquisition.capture.policy = QueuePolicy::kBlock;
    o.acquisition.capture.stall_timeout = std::numeric_limits<TimeNs>::max() / 4;
    o.acquisition.set_policy = QueuePolicy::kBlock;
    return o;
  }
  void Check() const {
    acquisition.Check();
    if (detect_queue_capacity < 1)
      throw std::invalid_argument("PipelineOptions.detect_queue_capacity must be >= 1");
    if (fusion_queue_capacity < 1)
      throw std::invalid_argument("PipelineOptions.fusion_queue_capacity must be >= 1");
    if (sink_queue_capacity < 1)
      throw std::invalid_argument("PipelineOptions.sink_queue_capacity must be >= 1");
  }
};

template <typename D, typename R>
class Pipeline {
 public:
  Pipeline(std::vector<std::unique_ptr<FrameSource>> sources, PipelineOptions options,
           PipelineStages<D, R> stages)
      : options_((options.Check(), options)),
        stages_(std::move(stages)),
        acquisition_(std::move(sources), options_.acquisition),
        sets_queue_(options_.fusion_queue_capacity, QueuePolicy::kBlock),
        sink_queue_(options_.sink_queue_capacity, options_.sink_policy) {
    if (!stages_.detect || !stages_.fuse || !stages_.sink) {
      throw std::invalid_argument("Pipeline: detect, fuse and sink must all be set");
    }
    for (int c = 0; c < acquisition_.num_cameras(); ++c) {
      workers_.push_back(std::make_unique<Worker>(options_.detect_queue_capacity));
    }
  }
  ~Pipeline() { Stop(); }
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // Camera state changes (from capture threads); set before Start().
  void SetCameraStateCallback(CameraStateCallback callback) {
    acquisition_.SetCameraStateCallback(std::move(callback));
  }

  void Start() {
    start_time_ = SteadyNowNs();
    for (int c = 0; c < num_cameras(); ++c) {
      workers_[c]->thread = std::thread([this, c] { DetectLoop(c); });
    }
    fusion_thread_ = std::thread([this] { FusionLoop(); });
    sink_thread_ = std::thread([this] { SinkLoop(); });
    dispatch_thread_ = std::thread([this] { DispatchLoop(); });
    acquisition_.Start();
    started_ = true;
  }

  // Stops capturing and drains stage by stage: every frame set already
  // synchronised still reaches the sink. Idempotent.
  void Stop() {
    if (!started_) return;
    acquisition_.Stop();
    Join();
  }

  // Waits until every source has ended and everything has drained.
  void Wait() {
    if (!started_) return;
    acquisition_.Join();
    Join();
  }
  bool finished() const { return finished_.load(); }
  int num_cameras() const { return acquisition_.num_cameras(); }

  PipelineStats Stats() const {
    PipelineStats stats;
    const TimeNs start = start_time_.load();
    stats.uptime_s = start > 0 ? static_cast<double>(SteadyNowNs() - start) * 1e-9 : 0;
    const SyncCounters sync = acquisition_.sync_counters();
    stats.complete_sets = sync.complete;
    stats.partial_sets = sync.partial;
    stats.dropped_sets = acquisition_.dropped_sets();
    stats.latency = latency_.Summary();
    stats.frame_sets = stats.latency.count;
    stats.frame_sets_per_s = stats.latency.rate_hz;
    stats.stages = acquisition_.StageStatsSnapshot();
    for (int c = 0; c < num_cameras(); ++c) {
      const Worker& w = *workers_[c];
      StageStats s;
      s.name = "detect[" + std::to_string(c) + "]";
      s.timing = w.timing.Summary();
      FillQueue(w.queue, &s);
      s.errors = w.errors.load();
      stats.stages.push_back(std::move(s));
    }
    StageStats fusion;
    fusion.name = "fusion";
    fusion.timing = fusion_timing_.Summary();
    FillQueue(sets_queue_, &fusion);
    fusion.errors = fusion_errors_.load();
    stats.stages.push_back(std::move(fusion));
    StageStats sink;
    sink.name = "sink";
    sink.timing = sink_timing_.Summary();
    FillQueue(sink_queue_, &sink);
    sink.errors = sink_errors_.load();
    stats.stages.push_back(std::move(sink));
    stats.cameras = acquisition_.CameraStats();
    return stats;
  }

 private:
  // One frame set on its way: detections arrive from the workers in any
  // order; fusion waits until all are in.
  struct Pending {
    DetectedSet<D> set;
    int remaining = 0;
    std::mutex mutex;
    std::condition_variable done;
    void Put(int camera, std::optional<D> detections) {
      std::lock_guard<std::mutex> lock(mutex);
      set.detections[camera] = std::move(detections);
      if (--remaining == 0) done.notify_all();
    }
    void Wait() {
      std::unique_lock<std::mutex> lock(mutex);
      done.wait(lock, [&] { return remaining == 0; });
    }
  };
  struct Worker {
    explicit Worker(int capacity) : queue(capacity, QueuePolicy::kBlock) {}
    BoundedQueue<std::shared_ptr<Pending>> queue;
    std::thread thread;
    TimingRecorder timing;
    std::atomic<std::int64_t> errors{0};
  };
  struct Output {
    std::shared_ptr<Pending> pending;
    R result;
  };

  template <typename Q>
  static void FillQueue(const Q& queue, StageStats* s) {
    const QueueCounters q = queue.counters();
    s->drops = q.dropped;
    s->queue_depth = q.depth;
    s->queue_capacity = q.capacity;
    s->queue_policy = QueuePolicyName(queue.policy());
  }

  void DispatchLoop() {
    // Room first, then the newest set: never hold a set while waiting.
    while (sets_queue_.WaitForRoom()) {
      std::optional<FrameSet> set = acquisition_.output().Pop();
      if (!set) break;
      auto pending = std::make_shared<Pending>();
      pending->set.detections.resize(set->frames.size());
      pending->remaining = set->Count();
      pending->set.frames = std::move(*set);
      // Queued for fusion first, so fusion sees sets in order.
      sets_queue_.Push(pending);
      for (int c = 0; c < num_cameras(); ++c) {
        if (pending->set.frames.Has(c)) workers_[c]->queue.Push(pending);
      }
    }
    for (auto& w : workers_) w->queue.Close();
    sets_queue_.Close();
  }

  void DetectLoop(int c) {
    Worker& w = *workers_[c];
    while (std::optional<std::shared_ptr<Pending>> job = w.queue.Pop()) {
      const Pending& p = **job;
      const TimeNs t0 = SteadyNowNs();
      const TimeNs cpu0 = ThreadCpuNs();
      std::optional<D> detections;
      try {
        detections = stages_.detect(*p.set.frames.frames[c]);
      } catch (const std::exception&) {
        ++w.errors;
      }
      const TimeNs t1 = SteadyNowNs();
      w.timing.Record(t1 - t0, t1, ThreadCpuNs() - cpu0);
      (*job)->Put(c, std::move(detections));
    }
  }

  void FusionLoop() {
    while (std::optional<std::shared_ptr<Pending>> pending = sets_queue_.Pop()) {
      (*pending)->Wait();
      const TimeNs t0 = SteadyNowNs();
      const TimeNs cpu0 = ThreadCpuNs();
      try {
        R result = stages_.fuse((*pending)->set);
        const TimeNs t1 = SteadyNowNs();
        fusion_timing_.Record(t1 - t0, t1, ThreadCpuNs() - cpu0);
        sink_queue_.Push(Output{std::move(*pending), std::move(result)});
      } catch (const std::exception&) {
        const TimeNs t1 = SteadyNowNs();
        fusion_timing_.Record(t1 - t0, t1, ThreadCpuNs() - cpu0);
        ++fusion_errors_;
      }
    }
    sink_queue_.Close();
  }

  void SinkLoop() {
    while (std::optional<Output> out = sink_queue_.Pop()) {
      const TimeNs t0 = SteadyNowNs();
      const TimeNs cpu0 = ThreadCpuNs();
      try {
        stages_.sink(out->pending->set, out->result);
      } catch (const std::exception&) {
        ++sink_errors_;
      }
      const TimeNs t1 = SteadyNowNs();
      sink_timing_.Record(t1 - t0, t1, ThreadCpuNs() - cpu0);
      latency_.Record(t1 - out->pending->set.frames.earliest_arrival, t1);
    }
    finished_ = true;
  }

  void Join() {
    for (std::thread* t : {&dispatch_thread_, &fusion_thread_, &sink_thread_}) {
      if (t->joinable()) t->join();
    }
    for (auto& w : workers_) {
      if (w->thread.joinable()) w->thread.join();
    }
  }

  PipelineOptions options_;
  PipelineStages<D, R> stages_;
  Acquisition acquisition_;
  std::vector<std::unique_ptr<Worker>> workers_;
  BoundedQueue<std::shared_ptr<Pending>> sets_queue_;
  BoundedQueue<Output> sink_queue_;
  std::thread dispatch_thread_, fusion_thread_, sink_thread_;
  TimingRecorder fusion_timing_, sink_timing_, latency_;
  std::atomic<std::int64_t> fusion_errors_{0}, sink_errors_{0};
  std::atomic<bool> finished_{false};
  bool started_ = false;
  std::atomic<TimeNs> start_time_{0};  // read by Stats() from other threads
};

}  // namespace skywatch
