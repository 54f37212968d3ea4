#include "engine/pipeline/stats.h"

#include <gtest/gtest.h>

namespace skywatch {
namespace {

TEST(TimingRecorder, MeanP99AndRate) {
  TimingRecorder r(1000);
  // 1..1000 ms, one every 10 ms: mean 500.5, p99 = 990 ms, rate 100 Hz.
  for (int i = 1; i <= 1000; ++i) r.Record(TimeNs{i} * 1'000'000, TimeNs{i} * 10'000'000);
  const TimingSummary s = r.Summary();
  EXPECT_EQ(s.count, 1000);
  EXPECT_NEAR(s.mean_ms, 500.5, 1e-9);
  EXPECT_NEAR(s.p99_ms, 990.0, 1e-9);
  EXPECT_NEAR(s.max_ms, 1000.0, 1e-9);
  EXPECT_NEAR(s.rate_hz, 100.0, 1e-6);
}

TEST(TimingRecorder, WindowKeepsTheRecentSamplesOnly) {
  TimingRecorder r(10);
  for (int i = 0; i < 100; ++i) r.Record(TimeNs{1'000'000}, TimeNs{i} * 1'000'000);
  for (int i = 100; i < 110; ++i) r.Record(TimeNs{5'000'000}, TimeNs{i} * 1'000'000);
  const TimingSummary s = r.Summary();
  EXPECT_EQ(s.count, 110);
  EXPECT_NEAR(s.mean_ms, (100 * 1.0 + 10 * 5.0) / 110, 1e-9);  // over everything
  EXPECT_NEAR(s.p99_ms, 5.0, 1e-9);                            // window: the last 10
  EXPECT_NEAR(s.rate_hz, 1000.0, 1e-6);
}

TEST(TimingRecorder, EmptyIsZero) {
  const TimingSummary s = TimingRecorder().Summary();
  EXPECT_EQ(s.count, 0);
  EXPECT_EQ(s.p99_ms, 0);
  EXPECT_EQ(s.rate_hz, 0);
}

}  // namespace
}  // namespace skywatch
