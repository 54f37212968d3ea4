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

TEST(TemporalFilter, AMoverThatStopsIsHeldForHoldFramesAStillBlobNever) {
  TemporalOptions o;
  o.hold_frames = 50;
  TemporalFilter f(o);
  std::mt19937 rng(3);
  std::normal_distribution<double> jitter(0, 0.5);
  // Two 4 px blobs: one flies 60 px and hovers, the other never moves.
  auto frame = [&](double mover_x) {
    f.Update({{mover_x + jitter(rng), 80 + jitter(rng), 4}, {300 + jitter(rng), 50, 4}});
    return f.Held();
  };
  for (int i = 0; i < 30; ++i) {
    const auto held = frame(100 + 2.0 * i);
    // Held from its first travel of 2 x 4 + 6 px on, the still blob never.
    if (i < 7 || i > 9) {
      ASSERT_EQ(held.size(), i > 9 ? 1u : 0u) << "flying, frame " << i;
    }
    if (!held.empty()) {
      EXPECT_NEAR(held[0].x, 100 + 2.0 * i, 2) << i;
    }
  }
  int held_hovering = 0, first_unheld = -1;
  for (int i = 0; i < 80; ++i) {
    const auto held = frame(158);
    held_hovering += static_cast<int>(held.size());
    if (held.empty() && first_unheld < 0) first_unheld = i;
  }
  // Its last travel was at most 8 px before the stop: held through about
  // hold_frames of hovering, then let go.
  EXPECT_GE(held_hovering, 42);
  EXPECT_LE(held_hovering, 51);
  EXPECT_EQ(first_unheld, held_hovering);
  // Missed this frame: not held (its pixels are not foreground anyway).
  TemporalFilter g(o);
  for (int i = 0; i < 20; ++i) g.Update({{10.0 + 3 * i, 10.0, 4}});
  EXPECT_EQ(g.Held().size(), 1u);
  g.Update({});
  EXPECT_TRUE(g.Held().empty());
  // hold_frames = 0: never held.
  o.hold_frames = 0;
  TemporalFilter h(o);
  for (int i = 0; i < 20; ++i) h.Update({{10.0 + 3 * i, 10.0, 4}});
  EXPECT_TRUE(h.Held().empty());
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
