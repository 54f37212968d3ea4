#include "engine/pipeline/acquisition.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "engine/core/clock.h"

namespace skywatch {

struct Acquisition::Camera {
  std::unique_ptr<FrameSource> source;
  std::unique_ptr<BoundedQueue<Frame>> queue;
  std::thread thread;
  TimingRecorder grab_timing;  // duration of Grab() calls that returned a frame

  mutable std::mutex mutex;  // the fields below
  CameraState state = CameraState::kStarting;
  std::int64_t frames = 0;
  std::int64_t faults = 0;
  std::int64_t reopen_attempts = 0;
  TimeNs last_frame = 0;
  std::string last_error;
};

void CaptureOptions::Check() const {
  if (queue_capacity < 1) throw std::invalid_argument("CaptureOptions.queue_capacity must be >= 1");
  if (grab_timeout.count() < 1)
    throw std::invalid_argument("CaptureOptions.grab_timeout must be >= 1 ms");
  if (stall_timeout <= 0) throw std::invalid_argument("CaptureOptions.stall_timeout must be > 0");
  if (retry_initial <= 0) throw std::invalid_argument("CaptureOptions.retry_initial must be > 0");
  if (retry_max < retry_initial)
    throw std::invalid_argument("CaptureOptions.retry_max must be >= retry_initial");
  if (!(backoff_factor >= 1))
    throw std::invalid_argument("CaptureOptions.backoff_factor must be >= 1");
}

void AcquisitionOptions::Check() const {
  sync.Check();
  capture.Check();
  if (set_queue_capacity < 1)
    throw std::invalid_argument("AcquisitionOptions.set_queue_capacity must be >= 1");
}

namespace {
int CheckedCount(const std::vector<std::unique_ptr<FrameSource>>& sources) {
  if (sources.empty()) throw std::invalid_argument("Acquisition: no frame source");
  for (const auto& s : sources) {
    if (!s) throw std::invalid_argument("Acquisition: null frame source");
  }
  return static_cast<int>(sources.size());
}
}  // namespace

Acquisition::Acquisition(std::vector<std::unique_ptr<FrameSource>> sources,
                         AcquisitionOptions options)
    : options_(options), synchronizer_(CheckedCount(sources), options.sync) {
  options_.Check();
  for (auto& source : sources) {
    auto camera = std::make_unique<Camera>();
    camera->source = std::move(source);
    camera->queue = std::make_unique<BoundedQueue<Frame>>(options_.capture.queue_capacity,
                                                          options_.capture.policy);
    cameras_.push_back(std::move(camera));
  }
  output_ =
      std::make_unique<BoundedQueue<FrameSet>>(options_.set_queue_capacity, options_.set_policy);
}

Acquisition::~Acquisition() { Stop(); }

void Acquisition::SetCameraStateCallback(CameraStateCallback callback) {
  if (started_) throw std::logic_error("Acquisition: set the state callback before Start()");
  state_callback_ = std::move(callback);
}

void Acquisition::Start() {
  if (started_) throw std::logic_error("Acquisition: Start() called twice");
  started_ = true;
  start_time_ = SteadyNowNs();
  captures_running_ = num_cameras();
  for (int c = 0; c < num_cameras(); ++c) {
    cameras_[c]->thread = std::thread([this, c] { CaptureLoop(c); });
  }
  sync_thread_ = std::thread([this] { SyncLoop(); });
}

void Acquisition::Stop() {
  {
    std::lock_guard<std::mutex> lock(stop_mutex_);
    stopping_ = true;
  }
  stop_cv_.notify_all();
  // A capture thread blocked on a full kBlock queue wakes up when it closes.
  for (auto& camera : cameras_) camera->queue->Close();
  Notify();
  Join();
}

void Acquisition::Join() {
  for (auto& camera : cameras_) {
    if (camera->thread.joinable()) camera->thread.join();
  }
  if (sync_thread_.joinable()) sync_thread_.join();
}

bool Acquisition::SleepUnlessStopping(TimeNs duration) {
  std::unique_lock<std::mutex> lock(stop_mutex_);
  return !stop_cv_.wait_for(lock, std::chrono::nanoseconds(duration), [&] { return stopping_; });
}

void Acquisition::Notify() {
  {
    std::lock_guard<std::mutex> lock(signal_mutex_);
    ++signal_count_;
  }
  signal_cv_.notify_all();
}

void Acquisition::SetState(int c, CameraState state, const std::string& reason) {
  Camera& camera = *cameras_[c];
  {
    std::lock_guard<std::mutex> lock(camera.mutex);
    if (camera.state == state) return;
    if (state == CameraState::kDown) ++camera.faults;
    if (state == CameraState::kDown) camera.last_error = reason;
    camera.state = state;
  }
  {
    std::lock_guard<std::mutex> lock(sync_mutex_);
    synchronizer_.SetActive(c, state == CameraState::kUp || state == CameraState::kStarting);
  }
  Notify();  // sets waiting for a camera that just went down can leave now
  if (state_callback_) state_callback_(c, state, reason);
}

void Acquisition::CaptureLoop(int c) {
  Camera& camera = *cameras_[c];
  const CaptureOptions& opt = options_.capture;
  TimeNs backoff = opt.retry_initial;
  bool open = false;
  TimeNs last_progress = SteadyNowNs();
  auto stopping = [&] {
    std::lock_guard<std::mutex> lock(stop_mutex_);
    return stopping_;
  };
  auto fault = [&](const std::string& why) {
    SetState(c, CameraState::kDown, why);
    if (open) {
      try {
        camera.source->Close();
      } catch (const std::exception&) {
        // Closing a broken device may fail as well; it is re-opened anyway.
      }
      open = false;
    }
    const bool keep_going = SleepUnlessStopping(backoff);
    backoff = std::min<TimeNs>(
        static_cast<TimeNs>(static_cast<double>(backoff) * opt.backoff_factor), opt.retry_max);
    std::lock_guard<std::mutex> lock(camera.mutex);
    ++camera.reopen_attempts;
    return keep_going;
  };

  while (!stopping()) {
    if (!open) {
      try {
        camera.source->Open();
        open = true;
        last_progress = SteadyNowNs();
      } catch (const std::exception& e) {
        if (!fault(std::string("open failed: ") + e.what())) break;
        continue;
      }
    }
    GrabResult result;
    const TimeNs t0 = SteadyNowNs();
    const TimeNs cpu0 = ThreadCpuNs();
    try {
      result = camera.source->Grab(opt.grab_timeout);
    } catch (const std::exception& e) {
      if (!fault(std::string("grab failed: ") + e.what())) break;
      continue;
    }
    const TimeNs t1 = SteadyNowNs();
    if (result.status == GrabStatus::kFrame) {
      result.frame.camera = c;
      result.frame.arrival = t1;
      camera.grab_timing.Record(t1 - t0, t1, ThreadCpuNs() - cpu0);
      SetState(c, CameraState::kUp, "");  // before the push: the synchroniser waits for it
      backoff = opt.retry_initial;
      last_progress = t1;
      {
        std::lock_guard<std::mutex> lock(camera.mutex);
        ++camera.frames;
        camera.last_frame = t1;
      }
      camera.queue->Push(std::move(result.frame));  // evictions are in the queue's counters
      Notify();
      continue;
    }
    if (result.status == GrabStatus::kEnd) {
      SetState(c, CameraState::kEnded, "end of stream");
      break;
    }
    if (t1 - last_progress >= opt.stall_timeout) {
      char why[96];
      std::snprintf(why, sizeof(why), "no frame for %.2f s",
                    static_cast<double>(t1 - last_progress) * 1e-9);
      if (!fault(why)) break;
    }
  }
  if (open) {
    try {
      camera.source->Close();
    } catch (const std::exception&) {
    }
  }
  {
    std::lock_guard<std::mutex> lock(sync_mutex_);
    synchronizer_.SetActive(c, false);
  }
  captures_running_.fetch_sub(1);
  Notify();
}

void Acquisition::SyncLoop() {
  std::int64_t seen_signal = -1;
  while (true) {
    {
      std::lock_guard<std::mutex> lock(signal_mutex_);
      seen_signal = signal_count_;
    }
    const bool captures_done = captures_running_.load() == 0;
    std::vector<FrameSet> sets;
    bool finished = false;
    std::optional<TimeNs> deadline;
    {
      std::lock_guard<std::mutex> lock(sync_mutex_);
      const TimeNs now = SteadyNowNs();
      for (int c = 0; c < num_cameras(); ++c) {
        while (synchronizer_.CanAccept(c)) {
          std::optional<Frame> frame = cameras_[c]->queue->TryPop();
          if (!frame) break;
          synchronizer_.Add(std::move(*frame), now);
        }
      }
      sets = synchronizer_.Poll(now);
      if (captures_done) {
        bool empty = true;
        for (auto& camera : cameras_) empty = empty && camera->queue->size() == 0;
        if (empty) {
          std::vector<FrameSet> rest = synchronizer_.Flush();
          for (FrameSet& s : rest) sets.push_back(std::move(s));
          finished = true;
        }
      }
      deadline = synchronizer_.NextDeadline();
    }
    for (FrameSet& set : sets) {
      const TimeNs now = SteadyNowNs();
      sync_wait_.Record(now - set.earliest_arrival, now);
      output_->Push(std::move(set));
    }
    if (finished) break;
    // Sleep until a frame arrives, a camera changes state, or the next
    // deadline (bounded, so a missed wake-up costs at most 20 ms).
    TimeNs wait = 20'000'000;
    if (deadline) wait = std::clamp<TimeNs>(*deadline - SteadyNowNs(), 0, wait);
    std::unique_lock<std::mutex> lock(signal_mutex_);
    signal_cv_.wait_for(lock, std::chrono::nanoseconds(wait),
                        [&] { return signal_count_ != seen_signal; });
  }
  sync_finished_ = true;
  output_->Close();
}

std::vector<CameraHealthStats> Acquisition::CameraStats() const {
  std::vector<CameraHealthStats> out;
  const TimeNs now = SteadyNowNs();
  for (int c = 0; c < num_cameras(); ++c) {
    const Camera& camera = *cameras_[c];
    CameraHealthStats h;
    h.name = camera.source->Describe();
    const SourceHealth source = camera.source->Health();
    h.source_errors = source.errors;
    h.drops = camera.queue->counters().dropped;
    h.fps = camera.grab_timing.Summary().rate_hz;
    {
      std::lock_guard<std::mutex> lock(camera.mutex);
      h.state = camera.state;
      h.frames = camera.frames;
      h.faults = camera.faults;
      h.reopen_attempts = camera.reopen_attempts;
      h.last_frame_age_s =
          camera.last_frame > 0 ? static_cast<double>(now - camera.last_frame) * 1e-9 : -1;
      h.last_error = camera.last_error.empty() ? source.last_error : camera.last_error;
    }
    {
      std::lock_guard<std::mutex> lock(sync_mutex_);
      h.late = synchronizer_.late_frames(c);
      h.missing = synchronizer_.missing(c);
    }
    out.push_back(std::move(h));
  }
  return out;
}

std::vector<StageStats> Acquisition::StageStatsSnapshot() const {
  std::vector<StageStats> out;
  for (int c = 0; c < num_cameras(); ++c) {
    const Camera& camera = *cameras_[c];
    StageStats s;
    s.name = "capture[" + std::to_string(c) + "]";
    s.timing = camera.grab_timing.Summary();
    const QueueCounters q = camera.queue->counters();
    s.drops = q.dropped;
    s.queue_depth = q.depth;
    s.queue_capacity = q.capacity;
    s.queue_policy = QueuePolicyName(camera.queue->policy());
    s.errors = camera.source->Health().errors;
    out.push_back(std::move(s));
  }
  StageStats sync;
  sync.name = "sync (wait)";
  sync.timing = sync_wait_.Summary();
  const QueueCounters q = output_->counters();
  sync.drops = q.dropped;
  sync.queue_depth = q.depth;
  sync.queue_capacity = q.capacity;
  sync.queue_policy = QueuePolicyName(output_->policy());
  {
    std::lock_guard<std::mutex> lock(sync_mutex_);
    sync.errors = synchronizer_.counters().late_frames;
  }
  out.push_back(std::move(sync));
  return out;
}

SyncCounters Acquisition::sync_counters() const {
  std::lock_guard<std::mutex> lock(sync_mutex_);
  return synchronizer_.counters();
}

}  // namespace skywatch
