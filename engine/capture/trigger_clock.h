#pragma once
// A software trigger for an array of cameras: SoftwareTrigger() on every
// open camera at the same tick, `rate_hz` ticks a second from one epoch, as
// a shared hardware trigger line would. Frame ids then count the same
// triggers on every camera (frame-id synchronisation), provided every
// camera is acquiring before the first tick: the clock waits up to
// `arm_timeout` for all of them to be open. A camera that is down is
// skipped (its capture thread re-opens it); one that re-opens later counts
// from its own start (docs/pipeline.md, "Trigger").
#include <atomic>
#include <chrono>
#include <cstdint>
#include <vector>

#include "engine/capture/aravis_source.h"
#include "engine/core/stoppable_thread.h"

namespace skywatch {

class SoftwareTriggerClock {
 public:
  SoftwareTriggerClock(std::vector<AravisSource*> cameras, double rate_hz,
                       std::chrono::milliseconds arm_timeout = std::chrono::seconds(2));
  // The destructor stops the clock.

  std::int64_t ticks() const { return ticks_.load(); }
  // Triggers that reached a camera, summed over the cameras.
  std::int64_t triggers() const { return triggers_.load(); }

 private:
  void Run(const StopSignal& stop);

  std::vector<AravisSource*> cameras_;
  std::chrono::nanoseconds period_;
  std::chrono::milliseconds arm_timeout_;
  std::atomic<std::int64_t> ticks_{0}, triggers_{0};
  StoppableThread thread_;  // last: stops before the members it uses go
};

}  // namespace skywatch
