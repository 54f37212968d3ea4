// Issue 6 acceptance on the simulator, through the CLI: `simulate --preset
// crossing --observations-only` then `track`, scored against gt.csv with CLEAR
// MOT and IDF1 (1 m threshold), the bird of gt_distractors.csv as "don't
// care", over 10 seeds. (tests/tracking/sim_tracking_test.cc runs the same
// preset in process.)
#include <gtest/gtest.h>

#include <filesystem>

#include "engine/io/csv_io.h"
#include "tests/metrics/mot_frames.h"
#include "tests/metrics/mot_metrics.h"
#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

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
    const auto frames = metrics::FramesFromRows(
        gt, ReadTracks(d + "/tracks.csv"), metrics::ReadDistractors(d + "/gt_distractors.csv"));
    const auto mot = metrics::ComputeClearMot(frames, 1.0);
    const auto idm = metrics::ComputeIdentityMetrics(frames, 1.0);
    std::cout << "seed " << seed << ": MOTA " << mot.mota << " IDF1 " << idm.idf1 << " IDSW "
              << mot.id_switches << " FN " << mot.false_negatives << " FP " << mot.false_positives
              << " RMSE " << mot.rmse_m << "\n";
    // The acceptance (score-based confirmation: three-view drones
    // are confirmed on their 4th point; docs/tracking.md).
    EXPECT_GE(mot.mota, 0.95) << "seed " << seed;
    EXPECT_GE(idm.idf1, 0.95) << "seed " << seed;
    EXPECT_EQ(mot.id_switches, 0) << "seed " << seed;
    EXPECT_EQ(mot.false_positives, 0) << "seed " << seed;
    EXPECT_LT(mot.rmse_m, 0.2) << "seed " << seed;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace skywatch
