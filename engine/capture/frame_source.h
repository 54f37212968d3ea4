#pragma once
// Frame sources behind one interface: video files, image folders, GenICam
// cameras through Aravis (aravis_source.h), and a generic callback (the
// simulator). The pipeline drives each source from its own capture thread:
// Open(), then Grab() in a loop, Close() on a fault or at the end; a source
// that throws or stops delivering is closed and re-opened with backoff.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <utility>

#include "engine/capture/frame.h"

namespace skywatch {

enum class GrabStatus {
  kFrame,    // `frame` holds an image
  kTimeout,  // nothing within the timeout (a live camera may be stalled)
  kEnd,      // the source is finished for good (end of a file, of a scenario)
};

struct GrabResult {
  GrabStatus status = GrabStatus::kTimeout;
  Frame frame;

  static GrabResult Of(Frame frame) { return {GrabStatus::kFrame, std::move(frame)}; }
  static GrabResult Timeout() { return {GrabStatus::kTimeout, {}}; }
  static GrabResult End() { return {GrabStatus::kEnd, {}}; }
};

// What a source reports about itself (readable from any thread).
struct SourceHealth {
  bool open = false;
  std::int64_t frames = 0;  // delivered by Grab()
  std::int64_t errors = 0;  // frames lost inside the source: decode failures,
                            // incomplete/corrupt buffers, unreadable images
  std::string last_error;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Throws (std::runtime_error, InputError for bad paths/options) on failure.
  virtual void Open() = 0;
  // The next frame (frame_id, time, image; `camera` and `arrival` are set by
  // the pipeline). Throws on a device error.
  virtual GrabResult Grab(std::chrono::milliseconds timeout) = 0;
  virtual void Close() = 0;
  virtual std::string Describe() const = 0;
  SourceHealth Health() const;

 protected:
  void SetOpen(bool open);
  void CountFrame();
  void CountError(const std::string& what);

 private:
  mutable std::mutex health_mutex_;
  SourceHealth health_;
};

// Paces a source to a fixed rate in real time (0 Hz = as fast as asked).
class Pacer {
 public:
  explicit Pacer(double rate_hz = 0) : rate_hz_(rate_hz) {}
  // Sleeps until the next tick; false if that is more than `timeout` away
  // (the caller reports a timeout and asks again later).
  bool Wait(std::chrono::milliseconds timeout);
  void Reset() { next_ = 0; }

 private:
  double rate_hz_;
  TimeNs next_ = 0;
};

// The trigger line of a simulated camera array: tick k fires at epoch + k /
// rate_hz, the epoch being the first call by any camera. Each camera takes
// the ticks in order and its frame id is the tick, so frame k is the same
// instant on every camera whatever the scheduling. A camera whose thread
// stalled catches up through the ticks it missed, at most `backlog_s` of
// them (older ones are lost, as a driver's buffer pool loses them). A
// per-camera pacer instead offset a stalled camera's frame ids for good, and
// frame-id synchronisation then never put two cameras in one set again.
class SharedTrigger {
 public:
  explicit SharedTrigger(double rate_hz, double backlog_s = 1.0);
  // The first tick after `last` (-1 before the first) that is at most
  // backlog_s old, once it has fired; -1 if it fires more than `timeout`
  // from now (after sleeping `timeout`: the caller reports a timeout).
  std::int64_t Next(std::int64_t last, std::chrono::milliseconds timeout);

 private:
  TimeNs period_;
  std::int64_t backlog_ticks_;
  std::atomic<TimeNs> epoch_{0};
};

// A source whose frames come from a function: the simulator, synthetic
// benchmark frames, test doubles. `grab` may throw (a device fault) or
// return Timeout (a stall) or End.
struct CallbackSourceOptions {
  std::string name = "callback";
  double rate_hz = 0;  // pace Grab() in real time; 0 = unpaced
  void Check() const;
};

class CallbackSource : public FrameSource {
 public:
  using GrabFn = std::function<GrabResult(std::chrono::milliseconds timeout)>;
  using HookFn = std::function<void()>;
  CallbackSource(GrabFn grab, CallbackSourceOptions options = {}, HookFn on_open = {},
                 HookFn on_close = {});
  void Open() override;
  GrabResult Grab(std::chrono::milliseconds timeout) override;
  void Close() override;
  std::string Describe() const override { return options_.name; }

 private:
  GrabFn grab_;
  CallbackSourceOptions options_;
  HookFn on_open_, on_close_;
  Pacer pacer_;
};

}  // namespace skywatch
