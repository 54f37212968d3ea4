// Several arrays in one site frame (issue 22, docs/scale-out.md "Several
// arrays"), offline: two arrays of four cameras 50 m apart, each an edge
// node's, each looking away from the other (tilted 45 degrees out), so that
// at 40 m their coverage overlaps only over the middle (two_arrays.h). A UAV
// crossing from one to the other is seen by array A alone, then by both,
// then by B alone; the fusion keeps one track, one id, from A's side to B's.
// handover_test.cc flies the same over the broker with two edge processes.
#include <gtest/gtest.h>

#include <map>
#include <vector>

#include "engine/pipeline/simulated_cameras.h"
#include "engine/pipeline/surveillance_pipeline.h"
#include "tests/scaleout/two_arrays.h"

namespace skywatch::scaleout {
namespace {

using testing::Crossing;
using testing::TwoArrays;

// The UAV's flight from A's side to B's through the fusion node's pipeline
// (offline on one rig of both arrays, over the simulator's candidates).
Crossing Fly(const sim::Scenario& scenario) {
  const auto frames = static_cast<std::int64_t>((scenario.duration_s - 1) * scenario.frame_rate);
  SimulatedObservations simulated(scenario, 1);
  SurveillanceOptions options;
  options.pipeline = PipelineOptions::Offline();
  options.detectors = simulated.Detectors();
  std::map<std::int64_t, std::vector<events::TrackState>> tracks;
  SurveillancePipeline pipeline(scenario.rig, simulated.Sources(0, frames), options,
                                [&](SurveillanceResult& r) { tracks[r.frame] = r.update.tracks; });
  pipeline.Start();
  pipeline.Wait();
  pipeline.Stop();
  EXPECT_EQ(static_cast<std::int64_t>(tracks.size()), frames);
  return testing::ScoreCrossing(scenario, tracks, frames);
}

TEST(ScaleOutArrays, ATrackHandsOverBetweenTwoOverlappingArraysKeepingItsId) {
  const Crossing c = Fly(TwoArrays(50));
  ASSERT_GE(c.seen.at('A'), 20);
  ASSERT_GE(c.seen.at('2'), 10);
  ASSERT_GE(c.seen.at('B'), 20);
  EXPECT_EQ(c.ids.size(), 1u);  // no new id at the hand-over
  int matched = 0;
  for (const auto& [who, n] : c.matched) matched += n;
  EXPECT_GE(matched, c.scored - c.scored / 20);
  EXPECT_GE(c.matched.at('A'), 10);
  EXPECT_GE(c.matched.at('B'), c.seen.at('B') - c.seen.at('B') / 20);
  EXPECT_EQ(c.extra, 0);
}

// The same arrays 110 m apart: a gap of several seconds that neither sees.
// The track coasts out and B's side is a new track, a new id (what the
// docs say of arrays without overlap; it also shows the check above can
// see an id change).
TEST(ScaleOutArrays, WithoutOverlapTheOtherArrayStartsANewTrack) {
  const Crossing c = Fly(TwoArrays(110));
  ASSERT_GE(c.seen.at('-'), 45);  // 3 s unseen
  EXPECT_EQ(c.seen.at('2'), 0);   // (the report above names every kind)
  EXPECT_EQ(c.ids.size(), 2u);
  EXPECT_GE(c.matched.at('B'), c.seen.at('B') - c.seen.at('B') / 10);
  EXPECT_EQ(c.extra, 0);
}

}  // namespace
}  // namespace skywatch::scaleout
