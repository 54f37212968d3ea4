#include "engine/capture/trigger_clock.h"

#include <algorithm>
#include <stdexcept>

namespace skywatch {

SoftwareTriggerClock::SoftwareTriggerClock(std::vector<AravisSource*> cameras, double rate_hz,
                                           std::chrono::milliseconds arm_timeout)
    : cameras_(std::move(cameras)), arm_timeout_(arm_timeout) {
  if (!(rate_hz > 0 && rate_hz <= 10000))
    throw std::invalid_argument("SoftwareTriggerClock: rate_hz must be in (0, 10000]");
  period_ = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate_hz));
  thread_.Start([this](const StopSignal& stop) { Run(stop); });
}

void SoftwareTriggerClock::Run(const StopSignal& stop) {
  using Clock = std::chrono::steady_clock;
  const auto all_open = [this] {
    for (const AravisSource* c : cameras_) {
      if (!c->Health().open) return false;
    }
    return true;
  };
  const auto arm_end = Clock::now() + arm_timeout_;
  while (!all_open() && Clock::now() < arm_end) {
    if (stop.WaitFor(std::chrono::milliseconds(10))) return;
  }
  // Ticks on a fixed grid from the epoch: a late wake-up neither shifts the
  // following ticks nor bursts to catch up (the ticks it missed are gone).
  const auto epoch = Clock::now();
  for (std::int64_t k = 0;;) {
    if (stop.WaitUntil(epoch + k * period_)) break;
    for (AravisSource* c : cameras_) {
      if (!c->Health().open) continue;
      try {
        c->SoftwareTrigger();
        ++triggers_;
      } catch (const std::exception&) {
        // Closed in between: its capture thread handles the fault.
      }
    }
    ++ticks_;
    k = std::max(k + 1, static_cast<std::int64_t>((Clock::now() - epoch) / period_) + 1);
  }
}

}  // namespace skywatch
