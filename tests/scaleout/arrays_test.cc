// Several arrays in one site frame (issue 22, docs/scale-out.md "Several
// arrays"): two arrays of four cameras 50 m apart, each an edge node's,
// each looking away from the other (tilted 45 degrees out), so that at 40 m
// their coverage overlaps only over the middle. A UAV crossing from one to
// the other is seen by array A alone, then by both, then by B alone; the
// fusion keeps one track, one id, from A's side to B's.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>

#include "engine/pipeline/simulated_cameras.h"
#include "engine/pipeline/surveillance_pipeline.h"
#include "engine/sim/simulator.h"
#include "tests/scaleout/simulated_edges.h"

namespace skywatch::scaleout {
namespace {

// Array A round (0, 0), B round (b_x, 0); the UAV flies from x = -40 to b_x + 40.
sim::Scenario TwoArrays(double b_x) {
  std::vector<testing::LensMount> cameras;
  for (const double centre : {0.0, b_x}) {
    const double out = centre == 0.0 ? 270 : 90;  // A looks west, B east
    for (const auto& [dx, dy] : {std::pair{-5, -5}, {5, -5}, {-5, 5}, {5, 5}})
      cameras.push_back({Eigen::Vector3d(centre + dx, dy, 0), 45, out});
  }
  // One UAV from 40 m west of A to 40 m east of B at 10 m/s, 40 m up; no
  // birds or clutter, so that every candidate is the UAV's.
  const double end_x = b_x + 40;
  return testing::DemoLensSite(cameras, 15,
                               R"({"duration_s": )" + std::to_string((end_x + 40) / 10 + 1) + R"(,
           "uavs": [{"id": "uav1", "wheelbase_mm": 650, "colour": [35, 35, 40],
                     "path": {"type": "waypoints", "points": [[-40, 0, 40], [)" +
                                   std::to_string(end_x) +
                                   R"(, 0, 40]], "speed_mps": 10, "loop": false}}],
           "birds": [],
           "observations": {"noise_sigma_px": 0.3, "miss_probability": 0.02,
                            "clutter_per_frame": 0}})");
}

struct Crossing {
  std::map<char, int> seen;     // frames seen by 'A' alone, both ('2'), 'B' alone, neither ('-')
  std::map<char, int> matched;  // of these, frames with a track within 3 m of the UAV
  std::set<TrackId> ids;        // those tracks' ids
  int scored = 0, extra = 0;    // frames scored; tracks not the UAV's
};

// The UAV's flight from A's side to B's through the fusion node's pipeline
// (offline on one rig of both arrays, over the simulator's candidates).
Crossing Fly(const sim::Scenario& scenario) {
  const std::vector<NodeCameras> nodes = testing::SimulatedNodes(scenario, 2);  // A, B
  const auto frames = static_cast<std::int64_t>((scenario.duration_s - 1) * scenario.frame_rate);
  Crossing out;
  // The geometry: who sees the UAV, frame by frame (its candidates).
  const auto messages = testing::SimulatedMessages(scenario, nodes, frames, 0);
  std::vector<char> seen_by(static_cast<std::size_t>(frames));
  for (std::int64_t k = 0; k < frames; ++k) {
    int a = 0, b = 0;
    for (std::size_t c = 0; c < messages[static_cast<std::size_t>(k)].size(); ++c)
      (c < 4 ? a : b) += !messages[static_cast<std::size_t>(k)][c].candidates.empty();
    seen_by[static_cast<std::size_t>(k)] = a >= 2 && b >= 2 ? '2'
                                           : a >= 2         ? 'A'
                                           : b >= 2         ? 'B'
                                                            : '-';
    ++out.seen[seen_by[static_cast<std::size_t>(k)]];
  }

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

  sim::Simulator truth(scenario, 1);
  for (std::int64_t k = 0; k < frames; ++k) {
    const Eigen::Vector3d uav = truth.Skip().uavs.at(0).state.position;
    if (k < 10) continue;  // the track's confirmation
    ++out.scored;
    bool found = false;
    for (const auto& t : tracks[k]) {
      const double d = (Eigen::Vector3d(t.position[0], t.position[1], t.position[2]) - uav).norm();
      if (d < 3.0 && !found) {
        found = true;
        out.ids.insert(t.id);
        ++out.matched[seen_by[static_cast<std::size_t>(k)]];
      } else {
        ++out.extra;
      }
    }
  }
  std::cerr << "frames seen by A alone " << out.seen['A'] << ", both " << out.seen['2']
            << ", B alone " << out.seen['B'] << ", neither " << out.seen['-']
            << "; tracked within 3 m: " << out.matched['A'] << ", " << out.matched['2'] << ", "
            << out.matched['B'] << ", " << out.matched['-'] << "; ids " << out.ids.size()
            << ", other tracks " << out.extra << " over " << out.scored << " frames\n";
  return out;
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
