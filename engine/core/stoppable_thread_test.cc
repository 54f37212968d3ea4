#include "engine/core/stoppable_thread.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>

namespace skywatch {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

TEST(StoppableThread, StopWakesALongWaitAtOnce) {
  std::atomic<bool> woke_by_stop{false};
  const auto start = Clock::now();
  {
    StoppableThread thread([&](const StopSignal& stop) { woke_by_stop = stop.WaitFor(1h); });
    std::this_thread::sleep_for(20ms);
  }  // the destructor stops and joins
  EXPECT_TRUE(woke_by_stop);
  EXPECT_LT(Clock::now() - start, 30s);  // not the hour
}

TEST(StoppableThread, WaitsRunOutWithoutAStop) {
  std::atomic<int> ticks{0};
  std::atomic<bool> any_stop{false};
  StoppableThread thread([&](const StopSignal& stop) {
    for (int i = 0; i < 3; ++i) {
      if (stop.WaitFor(1ms) || stop.WaitUntil(Clock::now() + 1ms)) any_stop = true;
      ++ticks;
    }
  });
  const auto deadline = Clock::now() + 30s;
  while (ticks < 3 && Clock::now() < deadline) std::this_thread::sleep_for(1ms);
  EXPECT_EQ(ticks, 3);
  EXPECT_FALSE(any_stop);
}

TEST(StoppableThread, StopIsIdempotentAndAfterStopEveryWaitReportsIt) {
  std::atomic<int> stops_seen{0};
  StoppableThread thread([&](const StopSignal& stop) {
    while (!stop.WaitFor(1h)) {
    }
    if (stop.stopped()) ++stops_seen;
    if (stop.WaitFor(1h)) ++stops_seen;  // returns at once
  });
  thread.Stop();
  thread.Stop();
  EXPECT_EQ(stops_seen, 2);
  StoppableThread none;  // no thread: stopping it is harmless
  none.Stop();
  EXPECT_THROW(thread.Start([](const StopSignal&) {}), std::logic_error);
}

TEST(StoppableThread, StartsLaterOnlyOnce) {
  std::atomic<bool> ran{false};
  StoppableThread thread;
  thread.Start([&](const StopSignal&) { ran = true; });
  EXPECT_THROW(thread.Start([](const StopSignal&) {}), std::logic_error);
  thread.Stop();
  EXPECT_TRUE(ran);
}

}  // namespace
}  // namespace skywatch
