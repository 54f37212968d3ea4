#include "engine/pipeline/stats.h"

#include "engine/pipeline/health_events.h"

#include <gtest/gtest.h>

namespace skywatch {
namespace {

TEST(TimingRecorder, MeanP50P99AndRate) {
  TimingRecorder r(1000);
  // 1..1000 ms, one every 10 ms: mean 500.5, p50 = 500 ms, p99 = 990 ms, rate 100 Hz.
  for (int i = 1; i <= 1000; ++i) r.Record(TimeNs{i} * 1'000'000, TimeNs{i} * 10'000'000);
  const TimingSummary s = r.Summary();
  EXPECT_EQ(s.count, 1000);
  EXPECT_NEAR(s.mean_ms, 500.5, 1e-9);
  EXPECT_NEAR(s.p50_ms, 500.0, 1e-9);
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
  EXPECT_NEAR(s.p50_ms, 5.0, 1e-9);
  EXPECT_NEAR(s.rate_hz, 1000.0, 1e-6);
}

TEST(TimingRecorder, SlowestSamplesOfTheWindowWithTheirNumberAndEnd) {
  TimingRecorder r(8);
  // 20 samples of 1 ms, but sample 3 (outside the final window), 13 and 17
  // are slow; the window holds samples 12..19.
  for (int i = 0; i < 20; ++i) {
    const double ms = i == 3 ? 90 : i == 13 ? 40 : i == 17 ? 60 : 1;
    r.Record(static_cast<TimeNs>(ms * 1e6), TimeNs{100 + i});
  }
  const TimingSummary s = r.Summary();
  ASSERT_EQ(s.slowest.size(), static_cast<size_t>(TimingSummary::kSlowest));
  EXPECT_EQ(s.slowest[0].index, 17);
  EXPECT_EQ(s.slowest[0].end, 117);
  EXPECT_DOUBLE_EQ(s.slowest[0].ms, 60.0);
  EXPECT_EQ(s.slowest[1].index, 13);
  EXPECT_DOUBLE_EQ(s.slowest[1].ms, 40.0);
  // Then the 1 ms ones, earliest first.
  EXPECT_EQ(s.slowest[2].index, 12);
  EXPECT_EQ(s.slowest[3].index, 14);
  EXPECT_EQ(TimingRecorder().Summary().slowest.size(), 0u);
}

TEST(TimingRecorder, CpuMeanIsOverTheSamplesThatCarryOne) {
  TimingRecorder r;
  r.Record(10'000'000, 1);  // wall only
  r.Record(20'000'000, 2, 4'000'000);
  r.Record(30'000'000, 3, 2'000'000);
  const TimingSummary s = r.Summary();
  EXPECT_DOUBLE_EQ(s.mean_ms, 20.0);
  EXPECT_DOUBLE_EQ(s.cpu_mean_ms, 3.0);
}

TEST(TimingRecorder, EmptyIsZero) {
  const TimingSummary s = TimingRecorder().Summary();
  EXPECT_EQ(s.count, 0);
  EXPECT_EQ(s.p99_ms, 0);
  EXPECT_EQ(s.rate_hz, 0);
}

TEST(HealthEvents, StatsBecomeAHealthUpdate) {
  PipelineStats stats;
  stats.frame_sets_per_s = 29.5;
  stats.latency.mean_ms = 3;
  stats.latency.p99_ms = 9;
  CameraHealthStats a;
  a.name = "video:a.mp4";
  a.state = CameraState::kUp;
  a.fps = 30;
  a.drops = 2;
  a.late = 1;
  a.source_errors = 4;
  a.last_frame_age_s = 0.03;
  CameraHealthStats b = a;
  b.name = "video:b.mp4";
  b.state = CameraState::kDown;
  stats.cameras = {a, b};
  StageStats detect;
  detect.name = "detect[0]";
  detect.timing.mean_ms = 5;
  detect.timing.p99_ms = 7;
  stats.stages = {detect};
  const events::HealthUpdate u = ToHealthUpdate(stats, 12.5, {"cam1"});
  EXPECT_EQ(u.t, 12.5);
  EXPECT_EQ(u.fps, 29.5);
  ASSERT_EQ(u.cameras.size(), 2u);
  EXPECT_EQ(u.cameras[0].id, "cam1");
  EXPECT_EQ(u.cameras[0].state, "ok");
  EXPECT_EQ(u.cameras[0].drops, 7);  // queue drops + late + undecodable
  EXPECT_EQ(u.cameras[1].id, "video:b.mp4");
  EXPECT_EQ(u.cameras[1].state, "offline");
  ASSERT_EQ(u.stages.size(), 2u);
  EXPECT_EQ(u.stages[0].stage, "detect[0]");
  EXPECT_EQ(u.stages[0].p99_ms, 7);
  EXPECT_EQ(u.stages[1].stage, "latency");
  EXPECT_EQ(u.stages[1].mean_ms, 3);
}

}  // namespace
}  // namespace skywatch
