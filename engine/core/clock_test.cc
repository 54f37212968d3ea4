#include "engine/core/clock.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace skywatch {
namespace {

// The steady clock is the one std::chrono::steady_clock reads, in ns.
TEST(Clock, SteadyNowCountsNanosecondsOfTheSteadyClock) {
  const TimeNs before = SteadyNowNs();
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const TimeNs after = SteadyNowNs();
  EXPECT_GE(after - before, 5'000'000);
  const TimeNs chrono_now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                std::chrono::steady_clock::now().time_since_epoch())
                                .count();
  EXPECT_GE(chrono_now, after);
  EXPECT_LT(chrono_now - after, 10'000'000'000LL);
}

// Thread CPU time grows with work done on the thread, not with sleeping.
TEST(Clock, ThreadCpuGrowsWithWorkNotWithSleep) {
  const TimeNs start = ThreadCpuNs();
  EXPECT_GT(start, 0);
  volatile double sink = 0;
  const TimeNs spin_end = SteadyNowNs() + 20'000'000;
  while (SteadyNowNs() < spin_end) sink = sink + 1.0;
  const TimeNs worked = ThreadCpuNs();
  EXPECT_GT(worked - start, 1'000'000) << "20 ms of spinning used under 1 ms of CPU";
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_LT(ThreadCpuNs() - worked, 25'000'000) << "50 ms asleep counted as CPU time";
}

}  // namespace
}  // namespace skywatch
