#include "engine/detection/temporal_filter.h"

#include <gtest/gtest.h>

#include <random>

namespace skywatch {
namespace {

TEST(TemporalFilter, SteadyMoverIsConfirmedAfterThreeHits) {
  TemporalFilter f;
  for (int i = 0; i < 10; ++i) {
    const auto c = f.Update({{100.0 + 3 * i, 50.0 - 1.5 * i, 8}});
    ASSERT_EQ(c.size(), 1u);
    EXPECT_EQ(c[0], i >= 2) << i;
  }
  EXPECT_EQ(f.num_tracklets(), 1);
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
