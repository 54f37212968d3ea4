// The pipeline machinery with stand-in stages: frame sets formed and
// delivered in order, per-camera detection on its own thread, stage errors
// contained, a camera that dies mid-run and comes back, drop-oldest under
// overload, and draining on Stop().
#include "engine/pipeline/pipeline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <thread>

#include "engine/core/clock.h"

namespace skywatch {
namespace {

constexpr TimeNs kMs = 1'000'000;

void SleepUntil(TimeNs t) {
  const TimeNs now = SteadyNowNs();
  if (t > now) std::this_thread::sleep_for(std::chrono::nanoseconds(t - now));
}

// A camera on a shared hardware trigger: tick k fires at t0 + k * period and
// the frame id is k. `mode(k)` decides whether tick k's frame is delivered,
// silently lost (the camera stalls) or the driver throws.
class TickCamera {
 public:
  enum class Mode { kDeliver, kSilent, kThrow };
  TickCamera(int camera, TimeNs t0, TimeNs period, std::int64_t end_tick,
             std::function<Mode(std::int64_t)> mode = {})
      : camera_(camera), t0_(t0), period_(period), end_tick_(end_tick), mode_(std::move(mode)) {}

  static int Pixel(int camera, std::int64_t tick) {
    return static_cast<int>((camera * 50 + tick) % 256);
  }

  std::unique_ptr<FrameSource> MakeSource() {
    CallbackSourceOptions o;
    o.name = "tick" + std::to_string(camera_);
    return std::make_unique<CallbackSource>(
        [this](std::chrono::milliseconds timeout) { return Grab(timeout); }, o,
        [this] {  // a re-opened camera resumes at the current trigger
          if (opened_) next_ = std::max(next_, (SteadyNowNs() - t0_) / period_ + 1);
          opened_ = true;
        });
  }

 private:
  GrabResult Grab(std::chrono::milliseconds timeout) {
    const TimeNs deadline = SteadyNowNs() + timeout.count() * kMs;
    while (true) {
      const std::int64_t k = next_;
      if (k >= end_tick_) return GrabResult::End();
      const TimeNs due = t0_ + k * period_;
      if (due > deadline) {
        SleepUntil(deadline);
        return GrabResult::Timeout();
      }
      SleepUntil(due);
      next_ = k + 1;
      const Mode mode = mode_ ? mode_(k) : Mode::kDeliver;
      if (mode == Mode::kSilent) continue;
      if (mode == Mode::kThrow)
        throw std::runtime_error("sensor fault at tick " + std::to_string(k));
      Frame f;
      f.frame_id = k;
      f.time = k * period_;
      f.image = cv::Mat(16, 16, CV_8UC1, cv::Scalar(Pixel(camera_, k)));
      return GrabResult::Of(std::move(f));
    }
  }

  int camera_;
  TimeNs t0_, period_;
  std::int64_t end_tick_;
  std::function<Mode(std::int64_t)> mode_;
  std::int64_t next_ = 0;  // only touched by the camera's capture thread
  bool opened_ = false;
};

struct Det {
  int camera = -1;
  std::int64_t frame_id = -1;
  int pixel = -1;
  std::thread::id thread;
};

struct Fused {
  FrameIndex index = 0;
  std::int64_t key = 0;
  CameraMask cameras = 0;
  int detections = 0;
};

using TestPipeline = Pipeline<Det, Fused>;

PipelineStages<Det, Fused> RecordingStages(std::vector<Fused>* out, std::mutex* mutex,
                                           std::vector<DetectedSet<Det>>* sets = nullptr) {
  PipelineStages<Det, Fused> stages;
  stages.detect = [](const Frame& f) {
    return Det{f.camera, f.frame_id, f.image.at<std::uint8_t>(0, 0), std::this_thread::get_id()};
  };
  stages.fuse = [](const DetectedSet<Det>& s) {
    Fused r{s.frames.index, s.frames.key, s.frames.cameras, 0};
    for (const auto& d : s.detections) r.detections += d.has_value();
    return r;
  };
  stages.sink = [out, mutex, sets](const DetectedSet<Det>& s, Fused& r) {
    std::lock_guard<std::mutex> lock(*mutex);
    out->push_back(r);
    if (sets) sets->push_back(s);
  };
  return stages;
}

const StageStats& Stage(const PipelineStats& stats, const std::string& name) {
  for (const StageStats& s : stats.stages) {
    if (s.name == name) return s;
  }
  throw std::runtime_error("no stage " + name);
}

std::vector<std::unique_ptr<FrameSource>> Sources(std::vector<std::unique_ptr<TickCamera>>& cams) {
  std::vector<std::unique_ptr<FrameSource>> sources;
  for (auto& c : cams) sources.push_back(c->MakeSource());
  return sources;
}

TEST(Pipeline, DeliversEverySynchronisedSetInOrderWithItsDetections) {
  const TimeNs t0 = SteadyNowNs() + 50 * kMs;
  std::vector<std::unique_ptr<TickCamera>> cams;
  for (int c = 0; c < 3; ++c) cams.push_back(std::make_unique<TickCamera>(c, t0, 10 * kMs, 60));
  PipelineOptions o;
  o.acquisition.sync.mode = SyncMode::kFrameId;
  o.acquisition.sync.max_wait = 1000 * kMs;  // no partial set even on a loaded machine
  o.acquisition.capture.policy = QueuePolicy::kBlock;
  o.acquisition.set_policy = QueuePolicy::kBlock;
  std::vector<Fused> out;
  std::vector<DetectedSet<Det>> sets;
  std::mutex mutex;
  TestPipeline pipeline(Sources(cams), o, RecordingStages(&out, &mutex, &sets));
  pipeline.Start();
  pipeline.Wait();
  ASSERT_TRUE(pipeline.finished());
  ASSERT_EQ(out.size(), 60u);
  std::map<int, std::set<std::thread::id>> detect_threads;
  for (int k = 0; k < 60; ++k) {
    EXPECT_EQ(out[k].index, k);
    EXPECT_EQ(out[k].key, k);
    EXPECT_EQ(out[k].cameras, CameraMask{0b111});
    EXPECT_EQ(out[k].detections, 3);
    for (int c = 0; c < 3; ++c) {
      ASSERT_TRUE(sets[k].detections[c].has_value());
      const Det& d = *sets[k].detections[c];
      EXPECT_EQ(d.camera, c);
      EXPECT_EQ(d.frame_id, k);
      EXPECT_EQ(d.pixel, TickCamera::Pixel(c, k));  // the detector saw this camera's frame k
      detect_threads[c].insert(d.thread);
    }
  }
  // Each camera's detector always runs on its own single thread.
  std::set<std::thread::id> all;
  for (auto& [c, ids] : detect_threads) {
    EXPECT_EQ(ids.size(), 1u) << c;
    all.insert(ids.begin(), ids.end());
  }
  EXPECT_EQ(all.size(), 3u);

  const PipelineStats stats = pipeline.Stats();
  EXPECT_EQ(stats.frame_sets, 60);
  EXPECT_EQ(stats.complete_sets, 60);
  EXPECT_EQ(stats.partial_sets, 0);
  EXPECT_EQ(stats.dropped_sets, 0);
  EXPECT_EQ(stats.latency.count, 60);
  EXPECT_GT(stats.latency.p99_ms, 0);
  EXPECT_GE(stats.latency.p99_ms, stats.latency.mean_ms * 0.5);
  ASSERT_EQ(stats.cameras.size(), 3u);
  for (const CameraHealthStats& c : stats.cameras) {
    EXPECT_EQ(c.state, CameraState::kEnded);
    EXPECT_EQ(c.frames, 60);
    EXPECT_EQ(c.drops, 0);
    EXPECT_EQ(c.missing, 0);
    EXPECT_EQ(c.faults, 0);
  }
  // capture x3, sync, detect x3, fusion, sink
  ASSERT_EQ(stats.stages.size(), 9u);
  EXPECT_EQ(stats.stages[4].name, "detect[0]");
  EXPECT_EQ(stats.stages[4].timing.count, 60);
  EXPECT_EQ(stats.stages[7].name, "fusion");
  EXPECT_EQ(stats.stages[8].timing.count, 60);
  EXPECT_NE(FormatStats(stats).find("detect[2]"), std::string::npos);
}

TEST(Pipeline, StageErrorsAreContainedAndCounted) {
  const TimeNs t0 = SteadyNowNs() + 20 * kMs;
  std::vector<std::unique_ptr<TickCamera>> cams;
  for (int c = 0; c < 2; ++c) cams.push_back(std::make_unique<TickCamera>(c, t0, 5 * kMs, 20));
  PipelineOptions o;
  o.acquisition.sync.mode = SyncMode::kFrameId;
  o.acquisition.sync.max_wait = 1000 * kMs;
  o.acquisition.capture.policy = QueuePolicy::kBlock;
  o.acquisition.set_policy = QueuePolicy::kBlock;
  std::vector<Fused> out;
  std::vector<DetectedSet<Det>> sets;
  std::mutex mutex;
  PipelineStages<Det, Fused> stages = RecordingStages(&out, &mutex, &sets);
  auto detect = stages.detect;
  stages.detect = [detect](const Frame& f) {
    if (f.camera == 1 && f.frame_id == 5) throw std::runtime_error("detector failure");
    return detect(f);
  };
  auto fuse = stages.fuse;
  stages.fuse = [fuse](const DetectedSet<Det>& s) {
    if (s.frames.key == 7) throw std::runtime_error("fusion failure");
    return fuse(s);
  };
  TestPipeline pipeline(Sources(cams), o, stages);
  pipeline.Start();
  pipeline.Wait();
  ASSERT_EQ(out.size(), 19u);  // set 7 lost in fusion
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_NE(out[i].key, 7);
    if (out[i].key == 5) {
      EXPECT_EQ(out[i].detections, 1);
      EXPECT_FALSE(sets[i].detections[1].has_value());
      EXPECT_TRUE(sets[i].frames.Has(1));  // the frame was there; its detection failed
    } else {
      EXPECT_EQ(out[i].detections, 2);
    }
  }
  const PipelineStats stats = pipeline.Stats();
  EXPECT_EQ(Stage(stats, "detect[0]").errors, 0);
  EXPECT_EQ(Stage(stats, "detect[1]").errors, 1);
  EXPECT_EQ(Stage(stats, "fusion").errors, 1);
  EXPECT_EQ(Stage(stats, "sink").errors, 0);
}

// One of three cameras dies mid-run (silently, or its driver throws) and
// comes back: frame sets keep coming with the other two, the camera is
// marked down then up again, its lost frames are counted, nothing crashes.
void RunFaultScenario(TickCamera::Mode fault) {
  constexpr TimeNs kPeriod = 10 * kMs;
  constexpr std::int64_t kOutBegin = 60, kOutEnd = 140, kEnd = 260;
  const TimeNs t0 = SteadyNowNs() + 50 * kMs;
  std::vector<std::unique_ptr<TickCamera>> cams;
  for (int c = 0; c < 3; ++c) {
    std::function<TickCamera::Mode(std::int64_t)> mode;
    if (c == 2) {
      mode = [fault](std::int64_t k) {
        return k >= kOutBegin && k < kOutEnd ? fault : TickCamera::Mode::kDeliver;
      };
    }
    cams.push_back(std::make_unique<TickCamera>(c, t0, kPeriod, kEnd, mode));
  }
  PipelineOptions o;  // real-time defaults: capture and frame sets drop the oldest
  o.acquisition.sync.mode = SyncMode::kFrameId;
  o.acquisition.sync.max_wait = 40 * kMs;
  o.acquisition.capture.stall_timeout = 150 * kMs;
  o.acquisition.capture.retry_initial = 40 * kMs;
  o.acquisition.capture.retry_max = 160 * kMs;
  std::vector<Fused> out;
  std::mutex mutex;
  TestPipeline pipeline(Sources(cams), o, RecordingStages(&out, &mutex));
  std::mutex transitions_mutex;
  std::vector<std::pair<int, CameraState>> transitions;
  pipeline.SetCameraStateCallback([&](int camera, CameraState state, const std::string&) {
    std::lock_guard<std::mutex> lock(transitions_mutex);
    transitions.emplace_back(camera, state);
  });
  pipeline.Start();
  // Mid-outage the camera is reported down while the others run on.
  SleepUntil(t0 + (kOutEnd - 10) * kPeriod);
  const PipelineStats mid = pipeline.Stats();
  EXPECT_EQ(mid.cameras[2].state, CameraState::kDown);
  EXPECT_EQ(mid.cameras[0].state, CameraState::kUp);
  EXPECT_EQ(mid.cameras[1].state, CameraState::kUp);
  EXPECT_GT(mid.cameras[2].last_frame_age_s, 0.5);
  EXPECT_LT(mid.cameras[0].last_frame_age_s, 0.5);
  pipeline.Wait();

  const PipelineStats stats = pipeline.Stats();
  std::cout << FormatStats(stats);
  int during = 0, after = 0, after_with_2 = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(out[i].key, out[i - 1].key);  // in order, never twice
    }
    EXPECT_TRUE(out[i].cameras & 0b011);
    if (out[i].key >= kOutBegin && out[i].key < kOutEnd) {
      ++during;
      EXPECT_FALSE(out[i].cameras & 0b100) << out[i].key;  // it delivered nothing then
      EXPECT_EQ(out[i].detections, __builtin_popcountll(out[i].cameras));
    }
    if (out[i].key >= kOutEnd + 40) {  // after the retry backoff
      ++after;
      after_with_2 += (out[i].cameras & 0b100) != 0;
    }
  }
  // 80 sets in the outage; a loaded machine may drop some (drop oldest).
  EXPECT_GE(during, 50) << "the pipeline must go on with the other cameras";
  EXPECT_GE(after, 50);
  EXPECT_GE(after_with_2, after * 9 / 10) << "the camera must rejoin";

  // Down, then up again; the healthy cameras never went down.
  std::vector<CameraState> cam2;
  for (auto& [c, s] : transitions) {
    if (c == 2) cam2.push_back(s);
    if (c != 2) {
      EXPECT_NE(s, CameraState::kDown);
    }
  }
  auto down = std::find(cam2.begin(), cam2.end(), CameraState::kDown);
  ASSERT_NE(down, cam2.end());
  EXPECT_NE(std::find(down, cam2.end(), CameraState::kUp), cam2.end());
  EXPECT_EQ(cam2.back(), CameraState::kEnded);

  EXPECT_GE(stats.cameras[2].faults, 1);
  EXPECT_GE(stats.cameras[2].reopen_attempts, 1);
  // Its 80 lost frames (and the first sets after its return) are counted.
  EXPECT_GE(stats.cameras[2].missing, kOutEnd - kOutBegin);
  EXPECT_LE(stats.cameras[2].missing, kOutEnd - kOutBegin + 40);
  for (int c = 0; c < 2; ++c) {
    EXPECT_EQ(stats.cameras[c].faults, 0);
    // A healthy camera is only missing from a set when its frame was dropped
    // (capture queue full on a loaded machine) or came late: all counted.
    EXPECT_LE(stats.cameras[c].missing, stats.cameras[c].drops + stats.cameras[c].late);
    EXPECT_LE(stats.cameras[c].missing, kEnd / 10);
  }
  EXPECT_EQ(stats.frame_sets, static_cast<std::int64_t>(out.size()));
}

TEST(PipelineFaults, CameraThatStopsDeliveringIsMarkedDownAndRejoins) {
  RunFaultScenario(TickCamera::Mode::kSilent);
}

TEST(PipelineFaults, CameraWhoseDriverThrowsIsMarkedDownAndRejoins) {
  RunFaultScenario(TickCamera::Mode::kThrow);
}

TEST(PipelineFaults, CameraThatNeverOpensDoesNotStallTheOthers) {
  const TimeNs t0 = SteadyNowNs() + 20 * kMs;
  std::vector<std::unique_ptr<TickCamera>> cams;
  for (int c = 0; c < 2; ++c) cams.push_back(std::make_unique<TickCamera>(c, t0, 10 * kMs, 40));
  std::vector<std::unique_ptr<FrameSource>> sources = Sources(cams);
  std::atomic<int> open_attempts{0};
  CallbackSourceOptions broken;
  broken.name = "unplugged";
  sources.push_back(std::make_unique<CallbackSource>(
      [](std::chrono::milliseconds) { return GrabResult::End(); }, broken,
      [&] {
        ++open_attempts;
        throw std::runtime_error("no such device");
      }));
  PipelineOptions o;
  o.acquisition.sync.mode = SyncMode::kFrameId;
  o.acquisition.sync.max_wait = 500 * kMs;  // only the unplugged camera may be missing
  o.acquisition.capture.retry_initial = 20 * kMs;
  o.acquisition.capture.retry_max = 80 * kMs;
  std::vector<Fused> out;
  std::mutex mutex;
  TestPipeline pipeline(std::move(sources), o, RecordingStages(&out, &mutex));
  pipeline.Start();
  // The 40 ticks end at t0 + 0.4 s; wait for 35 sets (on a loaded machine
  // that takes longer: the wait is up to 5 s, the backoff bound follows it).
  SleepUntil(t0 + 45 * 10 * kMs);
  const auto sets = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return out.size();
  };
  for (int i = 0; i < 450 && sets() < 35; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const double elapsed_s = static_cast<double>(SteadyNowNs() - (t0 - 20 * kMs)) * 1e-9;
  const PipelineStats stats = pipeline.Stats();
  const int attempts = open_attempts.load();
  pipeline.Stop();
  EXPECT_GE(out.size(), 35u);
  for (const Fused& f : out) EXPECT_EQ(f.cameras & 0b011, CameraMask{0b011});
  EXPECT_EQ(stats.cameras[2].state, CameraState::kDown);
  EXPECT_NE(stats.cameras[2].last_error.find("no such device"), std::string::npos);
  // Exponential backoff: 20, 40, 80, 80, ... ms: about 3 + elapsed / 80 ms
  // attempts (~9 over the usual 0.47 s), never one per frame.
  EXPECT_GE(attempts, 3);
  EXPECT_LE(attempts, 4 + static_cast<int>(elapsed_s / 0.08)) << elapsed_s << " s";
}

// Fusion far slower than the cameras: capture never blocks (cameras keep
// their rate), whole frame sets are dropped (oldest first) and counted, and
// what reaches the sink is still in order.
TEST(Pipeline, OverloadDropsOldestFrameSetsAndCaptureKeepsItsRate) {
  const TimeNs t0 = SteadyNowNs() + 20 * kMs;
  std::vector<std::unique_ptr<TickCamera>> cams;
  for (int c = 0; c < 2; ++c) cams.push_back(std::make_unique<TickCamera>(c, t0, 5 * kMs, 200));
  PipelineOptions o;
  o.acquisition.sync.mode = SyncMode::kFrameId;
  std::vector<Fused> out;
  std::mutex mutex;
  PipelineStages<Det, Fused> stages = RecordingStages(&out, &mutex);
  auto fuse = stages.fuse;
  stages.fuse = [fuse](const DetectedSet<Det>& s) {
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
    return fuse(s);
  };
  TestPipeline pipeline(Sources(cams), o, stages);
  pipeline.Start();
  pipeline.Wait();
  const PipelineStats stats = pipeline.Stats();
  // 200 ticks at 200 Hz = 1 s; fusion manages ~25 sets/s plus what is queued.
  EXPECT_LE(out.size(), 60u);
  EXPECT_GE(out.size(), 15u);
  EXPECT_GE(stats.dropped_sets, 100);
  for (int c = 0; c < 2; ++c) EXPECT_EQ(stats.cameras[c].frames, 200);  // nothing lost at capture
  for (size_t i = 1; i < out.size(); ++i) EXPECT_GT(out[i].key, out[i - 1].key);
  EXPECT_EQ(out.back().key, 199);  // latest wins: the newest set is never the one dropped
  EXPECT_EQ(stats.stages[2].name, "sync (wait)");
  EXPECT_EQ(stats.stages[2].drops, stats.dropped_sets);
}

TEST(Pipeline, StopDrainsEverySynchronisedSetToTheSink) {
  const TimeNs t0 = SteadyNowNs() + 20 * kMs;
  std::vector<std::unique_ptr<TickCamera>> cams;
  for (int c = 0; c < 3; ++c)
    cams.push_back(std::make_unique<TickCamera>(c, t0, 5 * kMs, 1'000'000));
  PipelineOptions o;
  o.acquisition.sync.mode = SyncMode::kFrameId;
  o.acquisition.set_policy = QueuePolicy::kBlock;
  std::vector<Fused> out;
  std::mutex mutex;
  PipelineStages<Det, Fused> stages = RecordingStages(&out, &mutex);
  auto detect = stages.detect;
  stages.detect = [detect](const Frame& f) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    return detect(f);
  };
  TestPipeline pipeline(Sources(cams), o, stages);
  pipeline.Start();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  pipeline.Stop();
  const PipelineStats stats = pipeline.Stats();
  EXPECT_TRUE(pipeline.finished());
  EXPECT_GE(out.size(), 20u);
  EXPECT_EQ(stats.complete_sets + stats.partial_sets, static_cast<std::int64_t>(out.size()));
  EXPECT_EQ(stats.dropped_sets, 0);
}

TEST(Pipeline, MissingStageIsRejected) {
  std::vector<std::unique_ptr<TickCamera>> cams;
  cams.push_back(std::make_unique<TickCamera>(0, 0, kMs, 1));
  PipelineStages<Det, Fused> stages;
  EXPECT_THROW(TestPipeline(Sources(cams), {}, stages), std::invalid_argument);
}

// SharedTrigger (frame_source.h): ticks in order at the rate; a camera
// that starts or stalls late catches up through the ticks it missed (within
// the backlog), beyond it loses the oldest; a tick too far away is a timeout.
TEST(SharedTrigger, TicksInOrderCatchUpWithinTheBacklogAndLoseTheOldestBeyond) {
  SharedTrigger trigger(100, /*backlog_s=*/0.05);  // 10 ms period, 5 ticks buffered
  const TimeNs start = SteadyNowNs();
  std::int64_t a = -1;
  for (int i = 0; i < 10; ++i) {
    const std::int64_t k = trigger.Next(a, std::chrono::milliseconds(100));
    ASSERT_EQ(k, a + 1);
    a = k;
  }
  // Ticks 0..9 fired at 0..90 ms: never early.
  EXPECT_GE(SteadyNowNs() - start, 89 * kMs);
  // A second camera that starts now is within the backlog: it begins at
  // tick >= 4 at once (ticks older than 5 periods are lost), then keeps pace.
  const std::int64_t b = trigger.Next(-1, std::chrono::milliseconds(100));
  EXPECT_GE(b, 3);
  // Camera a stalls for 100 ms (10 ticks): it resumes 5 ticks back, not 10.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const std::int64_t resumed = trigger.Next(a, std::chrono::milliseconds(100));
  EXPECT_GE(resumed, a + 5);
  // Caught up, the next tick is up to 10 ms away: a call with no timeout
  // times out (unless this thread was descheduled past a tick: then retry).
  std::int64_t next = resumed;
  int timeouts = 0;
  for (int i = 0; i < 20 && timeouts == 0; ++i) {
    const std::int64_t k = trigger.Next(next, std::chrono::milliseconds(0));
    if (k < 0)
      ++timeouts;
    else
      next = k;
  }
  EXPECT_EQ(timeouts, 1);
}

// Refused before any conversion to ticks: 1e9 / 0 is inf, and converting it
// to int64 was undefined behaviour (UBSan found it in the test above).
TEST(SharedTrigger, RefusesRatesAndBacklogsOutsideTheTickRange) {
  const double inf = std::numeric_limits<double>::infinity();
  for (const double rate : {0.0, -1.0, 1e-300, inf, std::nan("")})
    EXPECT_THROW(SharedTrigger{rate}, std::invalid_argument) << rate;
  for (const double backlog : {-1.0, 1e300, inf, std::nan("")})
    EXPECT_THROW((SharedTrigger{100, backlog}), std::invalid_argument) << backlog;
  EXPECT_NO_THROW((SharedTrigger{1e-6, 0}));  // one tick in 11.6 days
  EXPECT_NO_THROW((SharedTrigger{1e6, 3600}));
}

// A video's rate comes from its header, which a damaged file fills with
// anything: a tiny rate paces one tick a day (not a cast of 1e39 to int64),
// NaN and 0 do not pace.
TEST(Pacer, AnyRateFromAFileIsATickOrUnpaced) {
  Pacer slow(1e-30);
  EXPECT_TRUE(slow.Wait(std::chrono::milliseconds(1)));   // the first tick is now
  EXPECT_FALSE(slow.Wait(std::chrono::milliseconds(1)));  // the next one is a day away
  for (const double rate : {0.0, -5.0, std::nan("")}) {
    Pacer unpaced(rate);
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(unpaced.Wait(std::chrono::milliseconds(1))) << rate;
  }
}

}  // namespace
}  // namespace skywatch
