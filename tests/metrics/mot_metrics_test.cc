#include "tests/metrics/mot_metrics.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "tests/metrics/mot_frames.h"

namespace skywatch::metrics {
namespace {

MotObject At(std::int64_t id, double x) { return {id, Eigen::Vector3d(x, 0.0, 0.0)}; }

TEST(ClearMot, PerfectTrackingScoresOne) {
  std::vector<MotFrame> frames(3);
  for (auto& f : frames) {
    f.truth = {At(1, 0.0), At(2, 5.0)};
    f.hypotheses = {At(7, 0.1), At(8, 5.2)};
  }
  const ClearMotResult r = ComputeClearMot(frames, 1.0);
  EXPECT_EQ(r.num_truth, 6);
  EXPECT_EQ(r.matches, 6);
  EXPECT_EQ(r.false_negatives + r.false_positives + r.id_switches, 0);
  EXPECT_DOUBLE_EQ(r.mota, 1.0);
  EXPECT_NEAR(r.motp_m, 0.15, 1e-12);
  EXPECT_NEAR(r.rmse_m, std::sqrt((0.01 + 0.04) / 2), 1e-12);
  const IdentityResult id = ComputeIdentityMetrics(frames, 1.0);
  EXPECT_EQ(id.idtp, 6);
  EXPECT_DOUBLE_EQ(id.idf1, 1.0);
}

TEST(ClearMot, FarHypothesisIsOneMissAndOneFalsePositive) {
  std::vector<MotFrame> frames(1);
  frames[0].truth = {At(1, 0.0)};
  frames[0].hypotheses = {At(1, 1.5)};
  const ClearMotResult r = ComputeClearMot(frames, 1.0);
  EXPECT_EQ(r.false_negatives, 1);
  EXPECT_EQ(r.false_positives, 1);
  EXPECT_DOUBLE_EQ(r.mota, -1.0);
  EXPECT_DOUBLE_EQ(ComputeIdentityMetrics(frames, 1.0).idf1, 0.0);
}

TEST(ClearMot, IdSwitchCountedOnceAndIdf1Halved) {
  // One truth object; hypothesis 1 for two frames, then hypothesis 2.
  std::vector<MotFrame> frames(4);
  for (int k = 0; k < 4; ++k) {
    frames[k].truth = {At(1, k)};
    frames[k].hypotheses = {At(k < 2 ? 1 : 2, k + 0.1)};
  }
  const ClearMotResult r = ComputeClearMot(frames, 1.0);
  EXPECT_EQ(r.id_switches, 1);
  EXPECT_EQ(r.false_negatives, 0);
  EXPECT_EQ(r.false_positives, 0);
  EXPECT_DOUBLE_EQ(r.mota, 0.75);
  const IdentityResult id = ComputeIdentityMetrics(frames, 1.0);
  EXPECT_EQ(id.idtp, 2);
  EXPECT_EQ(id.idfn, 2);
  EXPECT_EQ(id.idfp, 2);
  EXPECT_DOUBLE_EQ(id.idf1, 0.5);
}

TEST(ClearMot, SwitchAfterGapIsStillASwitch) {
  // Matched to 1, then missed, then matched to 2: a switch (last match ever).
  std::vector<MotFrame> frames(3);
  frames[0].truth = {At(1, 0.0)};
  frames[0].hypotheses = {At(1, 0.0)};
  frames[1].truth = {At(1, 0.0)};
  frames[2].truth = {At(1, 0.0)};
  frames[2].hypotheses = {At(2, 0.0)};
  const ClearMotResult r = ComputeClearMot(frames, 1.0);
  EXPECT_EQ(r.id_switches, 1);
  EXPECT_EQ(r.false_negatives, 1);
  EXPECT_NEAR(r.mota, 1.0 - 2.0 / 3.0, 1e-12);
}

TEST(ClearMot, PreviousCorrespondenceIsKeptWhileValid) {
  // Frame 1: hypothesis 5 is closer to B, but it was A's match and is still
  // within the threshold of A, so A keeps it and B is a miss.
  std::vector<MotFrame> frames(2);
  frames[0].truth = {At(1, 0.0)};
  frames[0].hypotheses = {At(5, 0.1)};
  frames[1].truth = {At(1, 0.0), At(2, 0.5)};
  frames[1].hypotheses = {At(5, 0.4)};
  const ClearMotResult r = ComputeClearMot(frames, 1.0);
  EXPECT_EQ(r.matches, 2);
  EXPECT_EQ(r.false_negatives, 1);
  EXPECT_EQ(r.id_switches, 0);
  EXPECT_NEAR(r.motp_m, 0.25, 1e-12);
}

TEST(ClearMot, MatchingIsOptimalNotGreedy) {
  // Greedy from A would take h1 (0.3) and leave B without a match.
  std::vector<MotFrame> frames(1);
  frames[0].truth = {At(1, 0.0), At(2, 0.6)};
  frames[0].hypotheses = {At(11, 0.3), At(12, -0.5)};
  const ClearMotResult r = ComputeClearMot(frames, 1.0);
  EXPECT_EQ(r.matches, 2);
  EXPECT_EQ(r.false_negatives, 0);
  EXPECT_EQ(r.false_positives, 0);
  EXPECT_NEAR(r.motp_m, 0.4, 1e-12);
}

TEST(IdentityMetrics, GlobalMatchingIsOptimal) {
  // A coincides with h2 for 4 frames and with h1 for 5; B with h1 for 4.
  // Greedy A-h1 gives IDTP 5; the optimum A-h2 + B-h1 gives 8.
  std::vector<MotFrame> frames(9);
  for (int k = 0; k < 4; ++k) {
    frames[k].truth = {At(1, 0.0), At(2, 10.0)};
    frames[k].hypotheses = {At(101, 10.0), At(102, 0.0)};
  }
  for (int k = 4; k < 9; ++k) {
    frames[k].truth = {At(1, 0.0)};
    frames[k].hypotheses = {At(101, 0.0)};
  }
  const IdentityResult id = ComputeIdentityMetrics(frames, 1.0);
  EXPECT_EQ(id.idtp, 8);
  EXPECT_EQ(id.idfn, 13 - 8);
  EXPECT_EQ(id.idfp, 13 - 8);
  EXPECT_NEAR(id.idf1, 16.0 / 26.0, 1e-12);
  // CLEAR MOT on the same data: h101 switches from B to A at frame 4 but B
  // has gone; A switches from 102 to 101: one switch.
  EXPECT_EQ(ComputeClearMot(frames, 1.0).id_switches, 1);
}

TEST(Metrics, DuplicateIdsInAFrameAreRejected) {
  std::vector<MotFrame> frames(1);
  frames[0].truth = {At(1, 0.0), At(1, 3.0)};
  EXPECT_THROW(ComputeClearMot(frames, 1.0), std::invalid_argument);
  EXPECT_THROW(ComputeIdentityMetrics(frames, 1.0), std::invalid_argument);
}

TEST(Metrics, TrackOnADontCareObjectIsNeitherFalsePositiveNorMatch) {
  // Truth at 0, a bird at 10: hypothesis 5 follows the truth, 6 the bird, 7
  // is far from both.
  std::vector<MotFrame> frames(2);
  for (auto& f : frames) {
    f.truth = {At(1, 0.0)};
    f.dont_care = {At(0, 10.0)};
    f.hypotheses = {At(5, 0.2), At(6, 10.3), At(7, 20.0)};
  }
  EXPECT_EQ(CountDontCareHypotheses(frames, 1.0), 2);
  const ClearMotResult r = ComputeClearMot(frames, 1.0);
  EXPECT_EQ(r.num_hypotheses, 4);
  EXPECT_EQ(r.matches, 2);
  EXPECT_EQ(r.false_positives, 2);  // only hypothesis 7
  EXPECT_DOUBLE_EQ(r.mota, 0.0);
  const IdentityResult id = ComputeIdentityMetrics(frames, 1.0);
  EXPECT_EQ(id.idtp, 2);
  EXPECT_EQ(id.idfp, 2);
  // Without the bird declared, hypothesis 6 is a false positive too.
  for (auto& f : frames) f.dont_care.clear();
  EXPECT_EQ(ComputeClearMot(frames, 1.0).false_positives, 4);
}

TEST(Metrics, DontCareNeverTakesAHypothesisFromTheTruth) {
  // The bird passes right next to the truth: the joint matching gives the
  // one hypothesis to the closer truth, so it stays a match.
  std::vector<MotFrame> frames(1);
  frames[0].truth = {At(1, 0.0)};
  frames[0].dont_care = {At(0, 0.6)};
  frames[0].hypotheses = {At(5, 0.1)};
  const ClearMotResult r = ComputeClearMot(frames, 1.0);
  EXPECT_EQ(r.matches, 1);
  EXPECT_EQ(r.false_negatives, 0);
}

TEST(Metrics, FramesFromRowsScoresTheDistractorsAsDontCare) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "skywatch_metrics_distractors.csv").string();
  {
    std::ofstream out(path);
    out << "frame,t,id,kind,x,y,z\n0,0.0,bird1,bird,10,0,0\n1,0.05,bird1,bird,10.5,0,0\n"
           "5,0.25,bird1,bird,99,0,0\n";
  }
  const std::vector<DistractorRow> birds = ReadDistractors(path);
  std::filesystem::remove(path);
  ASSERT_EQ(birds.size(), 3u);
  EXPECT_EQ(birds[1].frame, 1);
  EXPECT_DOUBLE_EQ(birds[1].position.x(), 10.5);
  std::vector<GtRow> truth(2);
  truth[0].frame = 0;
  truth[1].frame = 1;
  truth[0].uav_id = truth[1].uav_id = "uav1";
  std::vector<TrackRow> tracks(4);
  tracks[0].frame = 0;  // on the drone
  tracks[1].frame = 1;
  tracks[2].frame = 0;  // on the bird
  tracks[2].x = 10.1;
  tracks[3].frame = 1;
  tracks[3].x = 10.4;
  tracks[0].track_id = tracks[1].track_id = 1;
  tracks[2].track_id = tracks[3].track_id = 2;
  const auto with = ComputeClearMot(FramesFromRows(truth, tracks, birds), 1.0);
  EXPECT_EQ(with.false_positives, 0);
  EXPECT_EQ(with.matches, 2);
  EXPECT_DOUBLE_EQ(with.mota, 1.0);
  const auto without = ComputeClearMot(FramesFromRows(truth, tracks), 1.0);
  EXPECT_EQ(without.false_positives, 2);
  EXPECT_THROW(ReadDistractors(path), std::runtime_error);  // gone
}

TEST(Metrics, Rmse) {
  EXPECT_DOUBLE_EQ(Rmse({}), 0.0);
  EXPECT_DOUBLE_EQ(Rmse({3.0, 4.0}), std::sqrt(12.5));
}

}  // namespace
}  // namespace skywatch::metrics
