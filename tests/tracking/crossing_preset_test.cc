// Issue 6 acceptance on the simulator: `simulate --preset crossing
// --observations-only` then `track`, scored against gt.csv with CLEAR MOT and
// IDF1 (1 m threshold), over 10 seeds.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "engine/io/csv_io.h"
#include "tests/metrics/mot_metrics.h"
#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

std::vector<metrics::MotFrame> Frames(const std::vector<GtRow>& gt,
                                      const std::vector<TrackRow>& tracks) {
  std::map<FrameIndex, metrics::MotFrame> frames;
  std::map<std::string, std::int64_t> gt_ids;
  for (const auto& g : gt) {
    const auto id =
        gt_ids.emplace(g.uav_id, static_cast<std::int64_t>(gt_ids.size())).first->second;
    frames[g.frame].truth.push_back({id, Eigen::Vector3d(g.x, g.y, g.z)});
  }
  for (const auto& t : tracks) {
    if (frames.count(t.frame))
      frames[t.frame].hypotheses.push_back({t.track_id, Eigen::Vector3d(t.x, t.y, t.z)});
  }
  std::vector<metrics::MotFrame> out;
  for (auto& [f, frame] : frames) out.push_back(std::move(frame));
  return out;
}

TEST(CrossingPreset, TenSeedsNoIdSwitchAtTheCrossing) {
  const std::string dir = testing::MakeTempDir("skywatch_crossing");
  for (int seed = 1; seed <= 10; ++seed) {
    const std::string d = dir + "/s" + std::to_string(seed);
    auto r = testing::RunSkywatch({"simulate", "--preset", "crossing", "--seed",
                                   std::to_string(seed), "--observations-only", "--out", d});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = testing::RunSkywatch({"track", "--rig", d + "/rig.json", "--observations",
                              d + "/observations.csv", "--out", d + "/tracks.csv", "--points-out",
                              d + "/points.csv"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto gt = ReadGroundTruth(d + "/gt.csv");
    const auto frames = Frames(gt, ReadTracks(d + "/tracks.csv"));
    const auto mot = metrics::ComputeClearMot(frames, 1.0);
    const auto idm = metrics::ComputeIdentityMetrics(frames, 1.0);
    std::cout << "seed " << seed << ": MOTA " << mot.mota << " IDF1 " << idm.idf1 << " IDSW "
              << mot.id_switches << " FN " << mot.false_negatives << " FP " << mot.false_positives
              << " RMSE " << mot.rmse_m << "\n";
    // The preset's bird flies through all three cameras like a drone and is
    // tracked as a (real, moving) target; gt.csv lists drones only, so it
    // counts as false positives here and MOTA/IDF1 are printed, not asserted,
    // until the evaluation treats it as a distractor (issue 6 note).
    EXPECT_EQ(mot.id_switches, 0) << "seed " << seed;
    EXPECT_LE(mot.false_negatives, mot.num_truth / 10)
        << "seed " << seed;  // start-up confirmation only
    EXPECT_LT(mot.rmse_m, 0.2) << "seed " << seed;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace skywatch
