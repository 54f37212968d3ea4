#include "engine/capture/frame_source.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "engine/core/clock.h"

namespace skywatch {

SourceHealth FrameSource::Health() const {
  std::lock_guard<std::mutex> lock(health_mutex_);
  return health_;
}

void FrameSource::SetOpen(bool open) {
  std::lock_guard<std::mutex> lock(health_mutex_);
  health_.open = open;
}

void FrameSource::CountFrame() {
  std::lock_guard<std::mutex> lock(health_mutex_);
  ++health_.frames;
}

void FrameSource::CountError(const std::string& what) {
  std::lock_guard<std::mutex> lock(health_mutex_);
  ++health_.errors;
  health_.last_error = what;
}

bool Pacer::Wait(std::chrono::milliseconds timeout) {
  if (!(rate_hz_ > 0)) return true;  // 0 (or NaN): as fast as asked
  // At most one tick a day: a rate read from a damaged video header (say
  // 1e-30 Hz) must not overflow the tick (a double beyond int64 in a cast is
  // undefined behaviour).
  const TimeNs period = static_cast<TimeNs>(std::min(1e9 / rate_hz_, 86400e9));
  const TimeNs now = SteadyNowNs();
  if (next_ == 0) next_ = now;
  if (next_ - now > std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count()) {
    std::this_thread::sleep_for(timeout);
    return false;
  }
  if (next_ > now) std::this_thread::sleep_for(std::chrono::nanoseconds(next_ - now));
  // Never accumulate a backlog after a stall: at most one period behind.
  next_ = std::max(next_ + period, SteadyNowNs() - period);
  return true;
}

namespace {
// Checked before any conversion: a double outside int64's range (1e9 / 0 is
// inf) converted to an integer is undefined behaviour (UBSan found it).
constexpr double kMaxTicks = 4e18;

double CheckedRate(double rate_hz) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz) || !(1e9 / rate_hz < kMaxTicks))
    throw std::invalid_argument("SharedTrigger: rate_hz must be > 0");
  return rate_hz;
}

double CheckedBacklog(double backlog_s, double rate_hz) {
  if (!(backlog_s >= 0) || !(backlog_s * rate_hz < kMaxTicks))
    throw std::invalid_argument("SharedTrigger: backlog_s must be >= 0 and finite");
  return backlog_s;
}
}  // namespace

SharedTrigger::SharedTrigger(double rate_hz, double backlog_s)
    : period_(static_cast<TimeNs>(1e9 / CheckedRate(rate_hz))),
      backlog_ticks_(
          static_cast<std::int64_t>(std::ceil(CheckedBacklog(backlog_s, rate_hz) * rate_hz))) {}

std::int64_t SharedTrigger::Next(std::int64_t last, std::chrono::milliseconds timeout) {
  const TimeNs now = SteadyNowNs();
  TimeNs epoch = 0;  // the first call sets it; later ones read it
  if (epoch_.compare_exchange_strong(epoch, now)) epoch = now;
  const std::int64_t fired = (now - epoch) / period_;  // the newest tick that has fired
  const std::int64_t k = std::max(last + 1, fired - backlog_ticks_);
  const TimeNs due = epoch + k * period_;
  if (due - now > std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count()) {
    std::this_thread::sleep_for(timeout);
    return -1;
  }
  if (due > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
  return k;
}

void CallbackSourceOptions::Check() const {
  if (name.empty()) throw std::invalid_argument("CallbackSourceOptions.name is empty");
  if (!(rate_hz >= 0)) throw std::invalid_argument("CallbackSourceOptions.rate_hz must be >= 0");
}

CallbackSource::CallbackSource(GrabFn grab, CallbackSourceOptions options, HookFn on_open,
                               HookFn on_close)
    : grab_(std::move(grab)),
      options_(std::move(options)),
      on_open_(std::move(on_open)),
      on_close_(std::move(on_close)),
      pacer_(options_.rate_hz) {
  options_.Check();
  if (!grab_) throw std::invalid_argument("CallbackSource: no grab function");
}

void CallbackSource::Open() {
  if (on_open_) on_open_();
  // The pacing schedule survives a re-open: a camera that was down for a
  // while resumes at its rate, it does not burst through the frames of its
  // outage (which ran it ahead of the other cameras, issue #8).
  SetOpen(true);
}

GrabResult CallbackSource::Grab(std::chrono::milliseconds timeout) {
  if (!pacer_.Wait(timeout)) return GrabResult::Timeout();
  GrabResult result = grab_(timeout);
  if (result.status == GrabStatus::kFrame) CountFrame();
  return result;
}

void CallbackSource::Close() {
  SetOpen(false);
  if (on_close_) on_close_();
}

}  // namespace skywatch
