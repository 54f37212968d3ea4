// Issue 6's acceptance from rendered video: the crossing scenarios of
// tests/pipeline/scenarios/ (2 UAVs crossing at 30, 60, 90, 120 and 150
// degrees; 3 and 4 UAVs crossing one point together, consecutive headings
// 60 and 45 degrees apart; 5 UAVs crossing one point in turn), each over the
// crossing preset's three 1024 px cameras with its bird, mast light and
// clouds, 5 s at 20 fps. The CTest fixture crossing_video renders each once
// and runs `skywatch track --video` on it, no option: the rig says its
// cameras are mono-visible (the committed model's detector for them: the
// adaptive radius)
// (render_track_video.cmake); these tests score tracks.csv against gt.csv at
// 1 m, the bird as "don't care" (docs/tracking.md "From rendered video:
// crossing scenarios"). Deterministic run to run (same seed, same bytes).
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "engine/io/csv_io.h"
#include "tests/pipeline/track_video_score.h"

namespace skywatch {
namespace {

// Closest approach of uav<k> and uav<k+1> (whose paths cross), k = 1..n-1,
// over the scenario (gt.csv): what makes each crossing a real one.
std::vector<double> ConsecutiveClosestApproaches(const std::string& name, int num_uavs) {
  std::map<FrameIndex, std::map<std::string, Eigen::Vector3d>> frames;
  for (const auto& g : ReadGroundTruth(testing::TrackVideoDir(name) + "/sim/gt.csv"))
    frames[g.frame][g.uav_id] = Eigen::Vector3d(g.x, g.y, g.z);
  std::vector<double> closest(num_uavs - 1, std::numeric_limits<double>::infinity());
  for (const auto& [frame, uavs] : frames) {
    for (int k = 1; k < num_uavs; ++k) {
      const auto a = uavs.find("uav" + std::to_string(k));
      const auto b = uavs.find("uav" + std::to_string(k + 1));
      if (a != uavs.end() && b != uavs.end())
        closest[k - 1] = std::min(closest[k - 1], (a->second - b->second).norm());
    }
  }
  return closest;
}

// Issue 6's acceptance on scenario `name` (`num_uavs` UAVs): MOTA and IDF1
// >= 0.95, no identity switch (so none at a crossing), the tracks closer to
// the truth than the raw localised points; and the scenario is what it
// claims: 5 s at 20 fps, every consecutive pair within 2 m of each other at
// its crossing.
void ExpectCrossing(const std::string& name, int num_uavs) {
  const testing::TrackVideoScore s = testing::ScoreTrackVideo(name, true);
  ASSERT_GT(s.mot.num_hypotheses, 0);
  EXPECT_EQ(s.mot.num_truth, num_uavs * 100);
  EXPECT_GE(s.mot.mota, 0.95);
  EXPECT_GE(s.identity.idf1, 0.95);
  EXPECT_EQ(s.mot.id_switches, 0);
  ASSERT_GT(s.drone_points, 0);
  EXPECT_LT(s.mot.rmse_m, s.point_rmse_m);
  const std::vector<double> closest = ConsecutiveClosestApproaches(name, num_uavs);
  for (std::size_t k = 0; k < closest.size(); ++k)
    EXPECT_LT(closest[k], 2.0) << "uav" << k + 1 << " and uav" << k + 2 << " do not cross";
}

// Measured with HEAD's engine (9566ffa: merged blobs are left out of every
// point, 9200bc7), seed 1, on every scenario: MOTA 0.97 (4 together 0.9675),
// IDF1 0.983-0.985, FN 3 a UAV (start-up: frames 0-2; 4 together 13 of 400),
// 0 FP, 0 IDSW, tracked RMSE 0.029-0.039 m against 0.044-0.049 m for the
// points. Before 9200bc7 (871c1bb) 30 deg and 3 together failed only the
// RMSE (0.096 vs 0.068 m, 0.121 vs 0.090 m: a track drawn towards the merged
// blob's point) and 4 together reached 0.9475 (uav1's track 1-1.4 m off for
// frames 54-57); docs/tracking.md has the engines of the day.
TEST(CrossingVideo, TwoUavsAt30Degrees) { ExpectCrossing("crossing_2x30", 2); }
TEST(CrossingVideo, TwoUavsAt60Degrees) { ExpectCrossing("crossing_2x60", 2); }
TEST(CrossingVideo, TwoUavsAt90Degrees) { ExpectCrossing("crossing_2x90", 2); }
TEST(CrossingVideo, TwoUavsAt120Degrees) { ExpectCrossing("crossing_2x120", 2); }
TEST(CrossingVideo, TwoUavsAt150Degrees) { ExpectCrossing("crossing_2x150", 2); }
TEST(CrossingVideo, ThreeUavsTogetherAt60Degrees) { ExpectCrossing("crossing_3x60", 3); }
TEST(CrossingVideo, FourUavsTogetherAt45Degrees) { ExpectCrossing("crossing_4x45", 4); }
// Five UAVs crossing one point in turn, 0.15 s apart.
TEST(CrossingVideo, FiveUavsInTurnAt36Degrees) { ExpectCrossing("crossing_5x36_staggered", 5); }

}  // namespace
}  // namespace skywatch
