#pragma once
// Synchronised acquisition: one capture thread per frame source feeding a
// bounded queue (capture never blocks by default: the oldest frame is
// dropped and counted), and a synchroniser thread that groups the frames
// into FrameSets and hands them on through another bounded queue.
//
// Camera faults: a source that throws, fails to open, or delivers nothing for
// `stall_timeout` is marked down (the synchroniser stops waiting for it),
// closed, and re-opened with exponential backoff; its first frame marks it up
// again and it rejoins the frame sets. A source that reports kEnd is ended.
// When every source has ended (or Stop() was called) the synchroniser
// flushes its open sets and closes the output queue: downstream stages drain.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "engine/capture/frame.h"
#include "engine/capture/frame_source.h"
#include "engine/pipeline/bounded_queue.h"
#include "engine/pipeline/stats.h"
#include "engine/pipeline/synchronizer.h"

namespace skywatch {

struct CaptureOptions {
  int queue_capacity = 4;                         // frames per camera
  QueuePolicy policy = QueuePolicy::kDropOldest;  // kBlock for offline files (no loss)
  std::chrono::milliseconds grab_timeout{100};    // one Grab() call
  TimeNs stall_timeout = 1'000'000'000;           // no frame this long: down
  TimeNs retry_initial = 100'000'000;             // first re-open delay
  TimeNs retry_max = 5'000'000'000;               // backoff ceiling
  double backoff_factor = 2.0;
  void Check() const;
};

struct AcquisitionOptions {
  SynchronizerOptions sync;
  CaptureOptions capture;
  int set_queue_capacity = 2;                         // frame sets waiting for detection
  QueuePolicy set_policy = QueuePolicy::kDropOldest;  // latest wins; kBlock for offline
  void Check() const;
};

// Called from a capture thread whenever a camera changes state.
using CameraStateCallback =
    std::function<void(int camera, CameraState state, const std::string& reason)>;

class Acquisition {
 public:
  Acquisition(std::vector<std::unique_ptr<FrameSource>> sources, AcquisitionOptions options);
  ~Acquisition();
  Acquisition(const Acquisition&) = delete;
  Acquisition& operator=(const Acquisition&) = delete;

  void SetCameraStateCallback(CameraStateCallback callback);  // before Start()
  void Start();
  // Stops the capture threads, flushes the synchroniser, closes output()
  // and joins. Idempotent.
  void Stop();
  // Returns when every capture thread and the synchroniser have finished
  // (all sources ended, or Stop()).
  void Join();

  BoundedQueue<FrameSet>& output() { return *output_; }
  int num_cameras() const { return static_cast<int>(cameras_.size()); }
  bool finished() const { return sync_finished_.load(); }

  std::vector<CameraHealthStats> CameraStats() const;
  std::vector<StageStats> StageStatsSnapshot() const;  // capture[...] and sync
  SyncCounters sync_counters() const;
  std::int64_t dropped_sets() const { return output_->counters().dropped; }

 private:
  struct Camera;
  void CaptureLoop(int c);
  void SyncLoop();
  void SetState(int c, CameraState state, const std::string& reason);
  bool SleepUnlessStopping(TimeNs duration);
  void Notify();

  AcquisitionOptions options_;
  std::vector<std::unique_ptr<Camera>> cameras_;
  std::unique_ptr<BoundedQueue<FrameSet>> output_;
  CameraStateCallback state_callback_;

  mutable std::mutex sync_mutex_;
  Synchronizer synchronizer_;
  TimingRecorder sync_wait_;  // first frame's arrival -> set emitted

  std::mutex signal_mutex_;
  std::condition_variable signal_cv_;
  std::int64_t signal_count_ = 0;

  std::mutex stop_mutex_;
  std::condition_variable stop_cv_;
  bool stopping_ = false;

  std::atomic<int> captures_running_{0};
  std::atomic<bool> sync_finished_{false};
  std::thread sync_thread_;
  bool started_ = false;
  TimeNs start_time_ = 0;
};

}  // namespace skywatch
