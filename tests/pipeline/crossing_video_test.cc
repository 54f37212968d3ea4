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
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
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
std::vector<double> ConsecutiveClosestApproaches(const std::string& dir, int num_uavs,
                                                 int* frames_within_1m = nullptr) {
  std::map<FrameIndex, std::map<std::string, Eigen::Vector3d>> frames;
  for (const auto& g : ReadGroundTruth(dir + "/sim/gt.csv"))
    frames[g.frame][g.uav_id] = Eigen::Vector3d(g.x, g.y, g.z);
  std::vector<double> closest(num_uavs - 1, std::numeric_limits<double>::infinity());
  for (const auto& [frame, uavs] : frames) {
    for (int k = 1; k < num_uavs; ++k) {
      const auto a = uavs.find("uav" + std::to_string(k));
      const auto b = uavs.find("uav" + std::to_string(k + 1));
      if (a == uavs.end() || b == uavs.end()) continue;
      const double d = (a->second - b->second).norm();
      closest[k - 1] = std::min(closest[k - 1], d);
      if (frames_within_1m != nullptr && k == 1 && d < 1.0) ++*frames_within_1m;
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
  // Closer than the points on the UAV-frames that have both (the fair
  // comparison: the tracks also cover the merge, where no point is made),
  // and no track drawn off by a merged blob over the whole run.
  ASSERT_GT(s.frames_with_both, 0);
  EXPECT_LT(s.tracked_rmse_with_point_m, s.point_rmse_with_track_m);
  EXPECT_LT(s.mot.rmse_m, 0.08);
  const std::vector<double> closest =
      ConsecutiveClosestApproaches(testing::TrackVideoDir(name), num_uavs);
  for (std::size_t k = 0; k < closest.size(); ++k)
    EXPECT_LT(closest[k], 2.0) << "uav" << k + 1 << " and uav" << k + 2 << " do not cross";
}

// The RMSE test compared all track-frames with all points until 2026-12-25,
// when the ViBe update-draw fix (docs/detection.md "Update draws") made 30
// deg's tracks 0.0450 m against the points' 0.0445 m over all frames but
// 0.030 against 0.044 m on the frames with both; 0.08 m bounds the failure
// it caught (0.096 and 0.121 m below).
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

// Issue 21's near-collision (tests/pipeline/near_collision.sh, docs/tracking.md
// "From rendered video: near-collisions"): two UAVs passing 0.136 m apart at
// a shallow angle (7.4 deg), within 1 m of each other for 1.45 s, one blob in
// every camera for most of it; three cameras, 5 s (the family's geometry of
// seed 24, flown with simulate's seed 1). Both identities kept through the
// merge and MOTA >= 0.95. Measured: MOTA 0.96, IDF1 0.980, 0 IDSW, 0 FP, FN
// 8 of 200 (start-up); main's tracker (46ab8a5) on the same det.csv: MOTA
// 0.69, IDF1 0.418, 2 IDSW, FN 60 (docs/tracking.md "From rendered video:
// near-collisions").
// On 2026-12-25 the ViBe update-draw fix (docs/detection.md "Update draws")
// made it fail (MOTA 0.525, 1 IDSW, FP 55): after the merge, cam1's merged
// blob and cam3's own bearings moved uav2's track 1.4 m along the rays. Its
// outcome then turned on the model's random draws (ViBe seeds 1-7: 4 passed
// with the old draws, 4 with the new). Since a group that any camera sees
// apart takes no blob, it passes for all seven seeds with the new draws
// (MOTA 0.96, 0 FP) and five of seven with the old (FP 1 for 4 and 6).
TEST(CrossingVideo, TwoUavsPassingDecimetresApartKeepTheirIds) {
  const std::string name = "near_collision_3cams";
  const testing::TrackVideoScore s = testing::ScoreTrackVideo(name, true);
  EXPECT_EQ(s.mot.num_truth, 200);
  EXPECT_GE(s.mot.mota, 0.95);
  EXPECT_GE(s.identity.idf1, 0.95);
  EXPECT_EQ(s.mot.id_switches, 0);
  EXPECT_EQ(s.mot.false_positives, 0);
  int within_1m = 0;
  const double closest =
      ConsecutiveClosestApproaches(testing::TrackVideoDir(name), 2, &within_1m)[0];
  EXPECT_GT(closest, 0.1);
  EXPECT_LT(closest, 0.3);
  EXPECT_GT(within_1m, 25);  // frames (measured 29: 1.45 s)
}

// By hand (not in CI: ~70 s a seed): the near-collision family's acceptance,
// `tests/pipeline/near_collision.sh measure SKYWATCH OUT 1 ... 20`, then
// SKYWATCH_NEAR_COLLISION_DIR=OUT pipeline_crossing_video_test
// --gtest_also_run_disabled_tests --gtest_filter='*NearCollisionFamily*':
// one line per seed and camera count, then per camera count the worst MOTA
// and IDF1 and the ID switches summed (docs/tracking.md).
TEST(CrossingVideo, DISABLED_NearCollisionFamily) {
  const char* out = std::getenv("SKYWATCH_NEAR_COLLISION_DIR");
  ASSERT_NE(out, nullptr) << "set SKYWATCH_NEAR_COLLISION_DIR to near_collision.sh's OUT";
  struct Summary {
    int runs = 0;
    double worst_mota = 1, worst_idf1 = 1, closest_min = 1e9, closest_max = 0;
    std::int64_t idsw = 0, fp = 0, fn = 0, truth = 0;
  };
  std::map<int, Summary> per_cameras;
  for (int seed = 1; seed <= 100; ++seed) {
    for (int cameras = 2; cameras <= 4; ++cameras) {
      const std::string dir =
          std::string(out) + "/seed" + std::to_string(seed) + "/cams" + std::to_string(cameras);
      if (!std::filesystem::exists(dir + "/tracks.csv")) continue;
      const testing::TrackVideoScore s = testing::ScoreTrackDir(dir, true);
      std::cout.clear();  // (an empty track.txt sets failbit)
      int within_1m = 0;
      const double closest = ConsecutiveClosestApproaches(dir, 2, &within_1m)[0];
      std::cout << std::fixed << std::setprecision(4) << "seed " << seed << " cams " << cameras
                << " closest " << closest << " m, " << within_1m << " frames within 1 m: MOTA "
                << s.mot.mota << " IDF1 " << s.identity.idf1 << " IDSW " << s.mot.id_switches
                << " FP " << s.mot.false_positives << " FN " << s.mot.false_negatives << "\n";
      Summary& m = per_cameras[cameras];
      ++m.runs;
      m.worst_mota = std::min(m.worst_mota, s.mot.mota);
      m.worst_idf1 = std::min(m.worst_idf1, s.identity.idf1);
      m.closest_min = std::min(m.closest_min, closest);
      m.closest_max = std::max(m.closest_max, closest);
      m.idsw += s.mot.id_switches;
      m.fp += s.mot.false_positives;
      m.fn += s.mot.false_negatives;
      m.truth += s.mot.num_truth;
    }
  }
  for (const auto& [cameras, m] : per_cameras)
    std::cout << "cameras " << cameras << ": " << m.runs << " seeds, closest " << m.closest_min
              << "-" << m.closest_max << " m, worst MOTA " << m.worst_mota << ", worst IDF1 "
              << m.worst_idf1 << ", IDSW " << m.idsw << ", FP " << m.fp << ", FN " << m.fn << " of "
              << m.truth << "\n";
  EXPECT_FALSE(per_cameras.empty());
}

}  // namespace
}  // namespace skywatch
