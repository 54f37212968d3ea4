#include "engine/detection/temporal_filter.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace skywatch {
namespace {

TEST(TemporalFilter, SteadyMoverIsConfirmedAfterThreeHits) {
  TemporalFilter f;
  // Past the start-up (the window is full of frames seen).
  for (int i = 0; i < 5; ++i) f.Update({});
  for (int i = 0; i < 10; ++i) {
    const auto c = f.Update({{100.0 + 3 * i, 50.0 - 1.5 * i, 8}});
    ASSERT_EQ(c.size(), 1u);
    EXPECT_EQ(c[0], i >= 2) << i;
  }
  EXPECT_EQ(f.num_tracklets(), 1);
}

TEST(TemporalFilter, AtTheStartTheHitRateOfTheFramesSeenCounts) {
  // 3 of 5 scaled to the frames seen since the start (or a Reset), at least
  // two hits: frames 1-3 need 2, frames 4 and 5 need 3 (ceil(3 x 4 / 5)).
  struct Case {
    int empty_frames;            // frames seen before the mover appears
    std::vector<bool> expected;  // per frame of the mover
  };
  for (const Case& c : {Case{0, {false, true, true, true, true, true}},
                        Case{2, {false, false, true, true, true, true}}}) {
    TemporalFilter f;
    for (int i = 0; i < c.empty_frames; ++i) f.Update({});
    for (int i = 0; i < static_cast<int>(c.expected.size()); ++i) {
      EXPECT_EQ(f.Update({{100.0 + 3 * i, 50.0, 8}})[0], c.expected[i])
          << "after " << c.empty_frames << " empty frames, hit " << i + 1;
    }
    f.Reset();
    EXPECT_FALSE(f.Update({{10.0, 10.0, 8}})[0]);  // one hit never confirms
    EXPECT_TRUE(f.Update({{12.0, 10.0, 8}})[0]);   // two in the two frames since the Reset
  }
}

TEST(TemporalFilter, AFastSmallTargetIsCoherentFromItsSecondHit) {
  // A 3 px drone moving 4.5 px a frame (the crossing preset's uav2 in cam2):
  // the tracklet's velocity is the displacement between its first two hits,
  // so its predictions fit from the third on. With the alpha-beta filter's
  // velocity growing from 0 instead, the lag made it incoherent in its 4th
  // and 5th frames and it was not reported there.
  TemporalFilter f;
  for (int i = 0; i < 12; ++i) {
    const auto c = f.Update({{375.0 + 0.2 * i, 342.0 + 4.5 * i, 3}});
    EXPECT_EQ(c[0], i >= 1) << "hit " << i + 1;
  }
}

TEST(TemporalFilter, HoveringTargetIsConfirmed) {
  TemporalFilter f;
  std::mt19937 rng(1);
  std::normal_distribution<double> jitter(0, 0.7);
  int confirmed = 0;
  for (int i = 0; i < 30; ++i) confirmed += f.Update({{60 + jitter(rng), 40 + jitter(rng), 6}})[0];
  EXPECT_GE(confirmed, 27);
}

TEST(TemporalFilter, FlickerAtRandomPlacesIsNeverConfirmed) {
  // Clutter: one blob a frame at a random place (cloud edges, leaves).
  TemporalFilter f;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0, 500);
  for (int i = 0; i < 200; ++i) EXPECT_FALSE(f.Update({{u(rng), u(rng), 5}})[0]) << i;
}

TEST(TemporalFilter, IncoherentJumpsInsideTheGateAreNotConfirmed) {
  // A blob that jumps back and forth by about its gate every frame (a
  // swaying branch's edge): persistent but not coherent.
  TemporalFilter f;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-9, 9);
  int confirmed = 0;
  for (int i = 0; i < 100; ++i) confirmed += f.Update({{200 + u(rng), 200 + u(rng), 4}})[0];
  EXPECT_LE(confirmed, 10);
}

TEST(TemporalFilter, ShortGapsAreBridged) {
  TemporalFilter f;
  int confirmed = 0;
  for (int i = 0; i < 20; ++i) {
    if (i % 4 == 3) {
      f.Update({});
      continue;
    }
    confirmed += f.Update({{10.0 + 2 * i, 10.0, 6}})[0];
  }
  EXPECT_GE(confirmed, 12);  // all but the first two hits
}

TEST(TemporalOptions, CheckNamesTheField) {
  TemporalOptions o;
  o.confirm_hits = 9;
  try {
    o.Check();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("confirm_hits"), std::string::npos);
  }
}

}  // namespace
}  // namespace skywatch
