#include "engine/pipeline/synchronizer.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace skywatch {
namespace {

constexpr TimeNs kMs = 1'000'000;

Frame MakeFrame(int camera, std::int64_t id, TimeNs time, TimeNs arrival = 0) {
  Frame f;
  f.camera = camera;
  f.frame_id = id;
  f.time = time;
  f.arrival = arrival;
  f.image = cv::Mat(2, 2, CV_8UC1, cv::Scalar(camera));
  return f;
}

SynchronizerOptions FrameIdOptions() {
  SynchronizerOptions o;
  o.mode = SyncMode::kFrameId;
  o.max_wait = 50 * kMs;
  return o;
}

TEST(Synchronizer, FrameIdCompleteSetsLeaveAtOnce) {
  Synchronizer sync(3, FrameIdOptions());
  EXPECT_TRUE(sync.Add(MakeFrame(0, 10, 100), 0));
  EXPECT_TRUE(sync.Add(MakeFrame(2, 10, 103), 0));
  EXPECT_TRUE(sync.Poll(1).empty());  // camera 1 is still expected
  EXPECT_TRUE(sync.Add(MakeFrame(1, 10, 101), 2));
  std::vector<FrameSet> sets = sync.Poll(2);
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].key, 10);
  EXPECT_EQ(sets[0].index, 0);
  EXPECT_EQ(sets[0].time, 100);  // earliest capture time
  EXPECT_EQ(sets[0].cameras, CameraMask{0b111});
  for (int c = 0; c < 3; ++c) {
    ASSERT_TRUE(sets[0].frames[c].has_value());
    EXPECT_EQ(sets[0].frames[c]->camera, c);
    EXPECT_EQ(sets[0].frames[c]->frame_id, 10);
  }
  EXPECT_EQ(sync.counters().complete, 1);
}

TEST(Synchronizer, MissingCameraDoesNotStallPastTheDeadline) {
  Synchronizer sync(3, FrameIdOptions());
  sync.Add(MakeFrame(0, 5, 0), 0);
  sync.Add(MakeFrame(1, 5, 0), 0);
  EXPECT_TRUE(sync.Poll(49 * kMs).empty());
  ASSERT_EQ(sync.NextDeadline(), 50 * kMs);
  std::vector<FrameSet> sets = sync.Poll(50 * kMs);
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].cameras, CameraMask{0b011});
  EXPECT_FALSE(sets[0].Has(2));
  EXPECT_FALSE(sets[0].frames[2].has_value());
  EXPECT_EQ(sync.counters().partial, 1);
  EXPECT_EQ(sync.counters().deadline_sets, 1);
  // Camera 2's frame for that set now comes late: dropped and counted.
  EXPECT_FALSE(sync.Add(MakeFrame(2, 5, 0), 51 * kMs));
  EXPECT_EQ(sync.late_frames(2), 1);
}

TEST(Synchronizer, CameraThatMovedOnReleasesTheSetEarly) {
  // Camera 1 lost frame 7 but delivered 8: set 7 need not wait for it.
  Synchronizer sync(2, FrameIdOptions());
  sync.Add(MakeFrame(0, 7, 0), 0);
  sync.Add(MakeFrame(1, 8, 0), 0);
  std::vector<FrameSet> sets = sync.Poll(1);
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].key, 7);
  EXPECT_EQ(sets[0].cameras, CameraMask{0b01});
  sync.Add(MakeFrame(0, 8, 0), 2);
  sets = sync.Poll(2);
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].key, 8);
  EXPECT_EQ(sets[0].index, 1);
  EXPECT_EQ(sets[0].cameras, CameraMask{0b11});
}

TEST(Synchronizer, InactiveCameraIsNotWaitedFor) {
  Synchronizer sync(3, FrameIdOptions());
  sync.SetActive(1, false);
  sync.Add(MakeFrame(0, 1, 0), 0);
  sync.Add(MakeFrame(2, 1, 0), 0);
  std::vector<FrameSet> sets = sync.Poll(0);
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].cameras, CameraMask{0b101});
  EXPECT_EQ(sync.counters().complete, 1);  // complete w.r.t. the active cameras
}

TEST(Synchronizer, SetsLeaveInKeyOrderAndIndexCountsFromTheFirstKey) {
  Synchronizer sync(2, FrameIdOptions());
  // Camera 0 runs ahead; camera 1 delivers 100..104 later.
  for (int id = 100; id < 105; ++id) sync.Add(MakeFrame(0, id, 0), 0);
  EXPECT_TRUE(sync.Poll(1).empty());
  for (int id = 100; id < 105; ++id) sync.Add(MakeFrame(1, id, 0), 2);
  std::vector<FrameSet> sets = sync.Poll(2);
  ASSERT_EQ(sets.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(sets[i].key, 100 + i);
    EXPECT_EQ(sets[i].index, i);
    EXPECT_EQ(sets[i].Count(), 2);
  }
}

TEST(Synchronizer, GigEVisionBlockIdsUnwrapAcrossCameras) {
  SynchronizerOptions o = FrameIdOptions();
  o.frame_id_wrap = 65536;
  o.frame_id_skips_zero = true;
  Synchronizer sync(2, o);
  std::vector<FrameSet> all;
  std::int64_t raw = 65530;
  for (int n = 0; n < 12; ++n) {
    sync.Add(MakeFrame(0, raw, n), n);
    sync.Add(MakeFrame(1, raw, n), n);
    for (FrameSet& s : sync.Poll(n)) all.push_back(std::move(s));
    raw = raw == 65535 ? 1 : raw + 1;  // 0 is never used
  }
  ASSERT_EQ(all.size(), 12u);
  for (int n = 0; n < 12; ++n) {
    EXPECT_EQ(all[n].key, 65529 + n);  // unwrapped, zero removed: continuous
    EXPECT_EQ(all[n].index, n);
    EXPECT_EQ(all[n].Count(), 2);
  }
  EXPECT_EQ(all[6].frames[0]->frame_id, 1);  // the raw id is kept on the frame
}

TEST(Synchronizer, TimestampModeGroupsWithinTolerance) {
  SynchronizerOptions o;
  o.mode = SyncMode::kTimestamp;
  o.tolerance = 5 * kMs;  // covers the spread of two jitters (4 ms)
  o.max_wait = 100 * kMs;
  Synchronizer sync(3, o);
  // 25 Hz with per-camera jitter up to 2 ms; camera 2 misses set 3.
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> jitter(-2000, 2000);
  std::vector<FrameSet> all;
  for (int n = 0; n < 10; ++n) {
    for (int c = 0; c < 3; ++c) {
      if (c == 2 && n == 3) continue;
      const TimeNs t = n * 40 * kMs + jitter(rng) * 1000;
      sync.Add(MakeFrame(c, -1, t), n * 40 * kMs);
    }
    for (FrameSet& s : sync.Poll(n * 40 * kMs)) all.push_back(std::move(s));
  }
  for (FrameSet& s : sync.Flush()) all.push_back(std::move(s));
  ASSERT_EQ(all.size(), 10u);
  for (int n = 0; n < 10; ++n) {
    EXPECT_EQ(all[n].index, n);
    EXPECT_EQ(all[n].Count(), n == 3 ? 2 : 3) << n;
    EXPECT_NEAR(static_cast<double>(all[n].time), n * 40.0 * kMs, 2.0 * kMs);
    for (int c = 0; c < 3; ++c) {
      if (all[n].Has(c)) {
        EXPECT_NEAR(static_cast<double>(all[n].frames[c]->time), n * 40.0 * kMs, 2.0 * kMs);
      }
    }
  }
  EXPECT_EQ(sync.counters().partial, 1);
}

// The host clock of host timestamps steps back an hour at tick 10: the
// sets go on at once on the new time line (without clock_step every later
// frame was late: no set for an hour).
TEST(Synchronizer, HostClockSteppedBackStartsANewTimeLine) {
  SynchronizerOptions o;
  o.mode = SyncMode::kTimestamp;
  o.tolerance = 5 * kMs;
  o.max_wait = 100 * kMs;
  constexpr TimeNs kStep = 3600'000 * kMs;
  // 25 Hz, three cameras 1 ms apart, every stamp before tick 10 an hour later.
  const auto run = [](Synchronizer& sync) {
    std::vector<FrameSet> sets;
    for (int n = 0; n < 20; ++n) {
      const TimeNs t = n * 40 * kMs + (n < 10 ? kStep : 0);
      for (int c = 0; c < 3; ++c) sync.Add(MakeFrame(c, -1, t + c * kMs), n * 40 * kMs);
      for (FrameSet& s : sync.Poll(n * 40 * kMs)) sets.push_back(std::move(s));
    }
    for (FrameSet& s : sync.Flush()) sets.push_back(std::move(s));
    return sets;
  };
  Synchronizer sync(3, o);
  const std::vector<FrameSet> all = run(sync);
  // Ticks 0-9, then tick 10 with the last camera to step only (the first
  // two's frames of that tick were dropped while they waited for it), then
  // 11-19 complete.
  ASSERT_EQ(all.size(), 20u);
  for (int n = 0; n < 20; ++n) {
    EXPECT_EQ(all[n].index, n);
    EXPECT_EQ(all[n].Count(), n == 10 ? 1 : 3) << n;
    EXPECT_NEAR(static_cast<double>(all[n].time), n * 40.0 * kMs + (n < 10 ? kStep : 0), 3.0 * kMs);
  }
  EXPECT_EQ(sync.counters().clock_steps, 1);
  EXPECT_EQ(sync.counters().step_dropped_frames, 2);
  EXPECT_EQ(sync.counters().late_frames, 0);

  o.clock_step = 0;  // off: the old behaviour, every frame after the step is late
  Synchronizer off(3, o);
  EXPECT_EQ(run(off).size(), 10u);
  EXPECT_EQ(off.counters().late_frames, 30);
}

// One camera's own clock restarts (not the host's): only its frames are
// lost, the others' sets go on; no new time line.
TEST(Synchronizer, ACameraWhoseClockSteppedAloneLosesOnlyItsFrames) {
  SynchronizerOptions o;
  o.mode = SyncMode::kTimestamp;
  o.tolerance = 5 * kMs;
  o.max_wait = 30 * kMs;
  Synchronizer sync(3, o);
  std::vector<FrameSet> all;
  for (int n = 0; n < 20; ++n) {
    const TimeNs now = n * 40 * kMs;
    const TimeNs t = 3600'000 * kMs + n * 40 * kMs;
    for (int c = 0; c < 3; ++c) {
      const TimeNs stamp = (c == 1 && n >= 10) ? (n - 10) * 40 * kMs : t + c * kMs;
      sync.Add(MakeFrame(c, -1, stamp), now);
    }
    for (FrameSet& s : sync.Poll(now + 35 * kMs)) all.push_back(std::move(s));
  }
  for (FrameSet& s : sync.Flush()) all.push_back(std::move(s));
  ASSERT_EQ(all.size(), 20u);
  for (int n = 0; n < 20; ++n) {
    EXPECT_EQ(all[n].Count(), n < 10 ? 3 : 2) << n;
    EXPECT_TRUE(all[n].Has(0) && all[n].Has(2)) << n;
  }
  EXPECT_EQ(sync.counters().clock_steps, 0);
  EXPECT_EQ(sync.counters().step_dropped_frames, 10);
}

TEST(Synchronizer, OverflowForcesTheOldestOut) {
  SynchronizerOptions o = FrameIdOptions();
  o.max_open_sets = 3;
  Synchronizer sync(2, o);
  for (int id = 0; id < 5; ++id) sync.Add(MakeFrame(0, id, 0), 0);
  EXPECT_FALSE(sync.CanAccept(0));  // 5 frames waiting >= 3
  EXPECT_TRUE(sync.CanAccept(1));
  std::vector<FrameSet> sets = sync.Poll(1);
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[0].key, 0);
  EXPECT_EQ(sets[1].key, 1);
  EXPECT_EQ(sync.open_sets(), 3);
  EXPECT_EQ(sync.counters().overflow_sets, 2);
}

// Issue #8: camera 1 was down and came back ahead of the others (a source
// that raced through its outage), so it had max_open_sets sets of its own
// open while cameras 0, 2, 3 were still filling earlier sets. Frames arrive
// one camera at a time with a Poll in between (as the synchroniser thread
// interleaves them). Overflow used to count every open set and force the
// oldest out as soon as camera 0 opened the next one, before cameras 2 and 3
// delivered it: their frames were then late, and the sets held camera 0 only.
TEST(Synchronizer, CameraAheadNeverPushesOutTheSetsOfTheOthers) {
  SynchronizerOptions o = FrameIdOptions();
  o.max_wait = std::numeric_limits<TimeNs>::max() / 4;  // offline: no deadline
  Synchronizer sync(4, o);
  std::vector<FrameSet> all;
  auto add = [&](int camera, std::int64_t id) {
    ASSERT_TRUE(sync.CanAccept(camera)) << camera << " " << id;
    EXPECT_TRUE(sync.Add(MakeFrame(camera, id, id), 0)) << id;
    for (FrameSet& s : sync.Poll(0)) all.push_back(std::move(s));
  };
  std::int64_t camera1_next = 80;  // its frames 60-79 were lost
  for (std::int64_t k = 60; k < 100; ++k) {
    add(0, k);
    while (camera1_next < 100 && sync.CanAccept(1)) add(1, camera1_next++);
    add(2, k);
    add(3, k);
  }
  for (FrameSet& s : sync.Flush()) all.push_back(std::move(s));
  ASSERT_EQ(all.size(), 40u);
  for (std::size_t n = 0; n < all.size(); ++n) {
    const std::int64_t k = 60 + static_cast<std::int64_t>(n);
    EXPECT_EQ(all[n].key, k);
    EXPECT_EQ(all[n].cameras, k < 80 ? CameraMask{0b1101} : CameraMask{0b1111}) << k;
  }
  EXPECT_EQ(sync.counters().late_frames, 0);
  EXPECT_EQ(sync.counters().overflow_sets, 0);
  EXPECT_EQ(sync.missing(1), 20);
  for (int c : {0, 2, 3}) EXPECT_EQ(sync.missing(c), 0) << c;
}

// A hardware-triggered array whose camera clocks drift apart (no PTP):
// camera 1 runs 3 ms a frame ahead of camera 0, camera 2 1.5 ms behind, and
// their GigE block ids wrap 65535 -> 1 halfway. By frame id every trigger is
// one complete set with its own cameras' frames; by timestamp the same
// frames fall apart once the drift passes the tolerance.
TEST(Synchronizer, FrameIdSetsHoldDespiteDriftingClocks) {
  const TimeNs drift[3] = {0, 3 * kMs, -1500'000};
  const auto run = [&](SynchronizerOptions o) {
    Synchronizer sync(3, o);
    std::vector<FrameSet> sets;
    for (int k = 0; k < 40; ++k) {
      const std::int64_t raw = (65515 + k - 1) % 65535 + 1;  // 65515..65535, 1..19
      const TimeNs now = k * 40 * kMs;                       // 25 Hz triggers
      for (int c = 0; c < 3; ++c) {
        sync.Add(MakeFrame(c, raw, 1'000'000 * kMs + now + k * drift[c]), now + c * kMs);
      }
      for (FrameSet& s : sync.Poll(now + 3 * kMs)) sets.push_back(std::move(s));
    }
    for (FrameSet& s : sync.Flush()) sets.push_back(std::move(s));
    return std::make_pair(sets, sync.counters());
  };
  SynchronizerOptions by_id = FrameIdOptions();
  by_id.frame_id_wrap = 65536;
  by_id.frame_id_skips_zero = true;
  const auto [sets, counters] = run(by_id);
  ASSERT_EQ(sets.size(), 40u);
  for (int k = 0; k < 40; ++k) {
    EXPECT_EQ(sets[k].index, k);
    ASSERT_EQ(sets[k].cameras, CameraMask{0b111}) << "set " << k;
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(sets[k].frames[c]->time, 1'000'000 * kMs + k * 40 * kMs + k * drift[c]);
    }
  }
  EXPECT_EQ(counters.complete, 40);
  EXPECT_EQ(counters.late_frames, 0);

  SynchronizerOptions by_time;
  by_time.mode = SyncMode::kTimestamp;
  by_time.tolerance = 5 * kMs;
  by_time.max_wait = 50 * kMs;
  const auto [time_sets, time_counters] = run(by_time);
  EXPECT_GT(time_counters.partial, 20) << "the drift (up to 117 ms) splits the sets";
  EXPECT_LT(time_counters.complete, 5);
}

// Live triggered cameras count ids from their own acquisition start: camera
// 2 started 60k triggers after the others did, camera 1 re-opens after a
// fault at trigger 30 and counts from 1 again (the others wrap 65535 -> 1
// meanwhile). With align_frame_ids each joining camera takes the key of the
// set that arrived with it (or the next key when it is first), so every
// trigger is one set; without it, their frames never meet the others'.
TEST(Synchronizer, AlignedFrameIdsRejoinCamerasWhoseCountersRestarted) {
  const auto run = [](bool align) {
    SynchronizerOptions o = FrameIdOptions();
    o.frame_id_wrap = 65536;
    o.frame_id_skips_zero = true;
    o.align_frame_ids = align;
    Synchronizer sync(3, o);
    std::vector<FrameSet> sets;
    const auto wrap = [](std::int64_t id) { return (id - 1) % 65535 + 1; };
    for (int k = 0; k < 50; ++k) {
      const TimeNs t = k * 40 * kMs;          // 25 Hz
      if (k == 20) sync.SetActive(1, false);  // stalled: marked down
      if (k == 30) sync.SetActive(1, true);   // re-opened
      // The rejoining camera is the first of its trigger; the others within 3 ms.
      const int order[3] = {k == 30 ? 1 : 0, k == 30 ? 0 : 1, 2};
      for (int c : order) {
        if (c == 1 && k >= 20 && k < 30) continue;
        const std::int64_t id = c == 0   ? wrap(65500 + k)
                                : c == 1 ? (k < 20 ? wrap(65500 + k) : k - 29)
                                         : 5000 + k;
        const TimeNs arrival = t + (c == order[0] ? 0 : 1 + c) * kMs;
        sync.Add(MakeFrame(c, id, t, arrival), arrival);
        for (FrameSet& s : sync.Poll(arrival)) sets.push_back(std::move(s));
      }
      for (FrameSet& s : sync.Poll(t + 5 * kMs)) sets.push_back(std::move(s));
    }
    for (FrameSet& s : sync.Flush()) sets.push_back(std::move(s));
    return sets;
  };
  const std::vector<FrameSet> sets = run(true);
  ASSERT_EQ(sets.size(), 50u);
  for (int k = 0; k < 50; ++k) {
    EXPECT_EQ(sets[k].index, k);
    const CameraMask expected = k >= 20 && k < 30 ? 0b101 : 0b111;
    EXPECT_EQ(sets[k].cameras, expected) << "set " << k;
    for (int c = 0; c < 3; ++c) {
      if (sets[k].Has(c)) {
        EXPECT_EQ(sets[k].frames[c]->time, k * 40 * kMs) << "set " << k;
      }
    }
  }
  // Without alignment camera 2 is never in a set with camera 0.
  int together = 0;
  for (const FrameSet& s : run(false)) together += s.Has(0) && s.Has(2);
  EXPECT_EQ(together, 0);
}

TEST(Synchronizer, DuplicateFrameIsDropped) {
  Synchronizer sync(2, FrameIdOptions());
  EXPECT_TRUE(sync.Add(MakeFrame(0, 3, 0), 0));
  EXPECT_FALSE(sync.Add(MakeFrame(0, 3, 0), 0));
  EXPECT_EQ(sync.counters().duplicate_frames, 1);
}

TEST(Synchronizer, BadOptionsAreRejected) {
  SynchronizerOptions o;
  o.max_open_sets = 0;
  EXPECT_THROW(Synchronizer(2, o), std::invalid_argument);
  EXPECT_THROW(Synchronizer(0, {}), std::invalid_argument);
  SynchronizerOptions step;
  step.clock_step = step.tolerance;  // a step must be more than the tolerance
  EXPECT_THROW(Synchronizer(2, step), std::invalid_argument);
  Synchronizer sync(2, {});
  EXPECT_THROW(sync.Add(MakeFrame(5, 0, 0), 0), std::invalid_argument);
}

}  // namespace
}  // namespace skywatch
