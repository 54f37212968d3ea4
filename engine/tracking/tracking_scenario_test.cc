// Acceptance of the tracker on synthetic 3D point streams: 2-5 drones with
// crossings at 30-150 degrees, anisotropic point noise, 10 % misses,
// clutter, a bird seen briefly and a static ghost. Scored with the standard
// metrics of tests/metrics.
#include <gtest/gtest.h>

#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "engine/tracking/synthetic_stream.h"
#include "engine/tracking/tracker.h"
#include "tests/metrics/mot_metrics.h"

namespace skywatch {
namespace {

constexpr double kMatchThresholdM = 1.0;

struct RunResult {
  metrics::ClearMotResult mot;
  metrics::IdentityResult identity;
  double raw_rmse_m = 0.0;
  std::vector<SyntheticFrame> frames;
  std::vector<std::vector<TrackState>> reported;  // per frame
};

RunResult RunScenario(const std::vector<SyntheticTarget>& targets, const SyntheticStreamOptions& so,
                      const TrackerOptions& to = {}) {
  RunResult r;
  r.frames = GenerateStream(targets, so);
  Tracker tracker(to);
  std::vector<metrics::MotFrame> mot_frames;
  std::vector<double> raw_errors;
  for (const SyntheticFrame& frame : r.frames) {
    r.reported.push_back(tracker.Update(frame.frame, frame.time, frame.points));
    metrics::MotFrame mf;
    for (const auto& t : frame.truth) mf.truth.push_back({t.id, t.position});
    for (const auto& s : r.reported.back()) mf.hypotheses.push_back({s.id, s.position});
    mot_frames.push_back(mf);
    for (size_t j = 0; j < frame.points.size(); ++j)
      for (const auto& t : frame.truth)
        if (t.id == frame.point_source[j])
          raw_errors.push_back((frame.points[j].position_in_world - t.position).norm());
  }
  r.mot = metrics::ComputeClearMot(mot_frames, kMatchThresholdM);
  r.identity = metrics::ComputeIdentityMetrics(mot_frames, kMatchThresholdM);
  r.raw_rmse_m = metrics::Rmse(raw_errors);
  return r;
}

std::string Summary(const RunResult& r) {
  std::ostringstream s;
  s << "MOTA " << r.mot.mota << " IDF1 " << r.identity.idf1 << " FN " << r.mot.false_negatives
    << " FP " << r.mot.false_positives << " IDSW " << r.mot.id_switches << " GT " << r.mot.num_truth
    << " RMSE tracked " << r.mot.rmse_m << " raw " << r.raw_rmse_m;
  return s.str();
}

SyntheticStreamOptions StreamOptions(std::uint64_t seed) {
  SyntheticStreamOptions so;
  so.seed = seed;
  so.miss_probability = 0.1;
  so.clutter_per_frame = 2.0;
  so.near_clutter_per_frame = 0.1;
  so.merge_distance_m = 0.5;
  return so;
}

class SwarmTest : public ::testing::TestWithParam<int> {};

TEST_P(SwarmTest, MotaIdf1AndRmse) {
  const int n = GetParam();
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    SyntheticStreamOptions so = StreamOptions(seed * 100 + n);
    so.duration_s = 20.0;
    auto targets = SwarmScenario(n, so.duration_s, 8.0, 0.6, seed);
    AddBirdAndGhost(5.0, 0.2, seed, &targets);
    const RunResult r = RunScenario(targets, so);
    std::cout << "[swarm n=" << n << " seed=" << seed << "] " << Summary(r) << "\n";
    EXPECT_GE(r.mot.mota, 0.95) << Summary(r);
    EXPECT_GE(r.identity.idf1, 0.95) << Summary(r);
    EXPECT_LT(r.mot.rmse_m, r.raw_rmse_m) << Summary(r);
  }
}
INSTANTIATE_TEST_SUITE_P(Drones, SwarmTest, ::testing::Values(2, 3, 4, 5));

TEST(CrossingTest, NoIdSwitchAt30To150DegreesOverTenSeeds) {
  std::int64_t total_switches = 0;
  double worst_mota = 1.0, worst_idf1 = 1.0;
  for (double angle : {30.0, 60.0, 90.0, 120.0, 150.0}) {
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      SyntheticStreamOptions so = StreamOptions(seed * 7 + static_cast<int>(angle));
      so.duration_s = 20.0;
      auto targets = CrossingScenario(angle, so.duration_s, 8.0, 0.3, seed);
      AddBirdAndGhost(3.0 + 0.3 * seed, 0.2, seed, &targets);
      const RunResult r = RunScenario(targets, so);
      EXPECT_EQ(r.mot.id_switches, 0)
          << "angle " << angle << " seed " << seed << ": " << Summary(r);
      EXPECT_GE(r.mot.mota, 0.95) << "angle " << angle << " seed " << seed << ": " << Summary(r);
      EXPECT_GE(r.identity.idf1, 0.95)
          << "angle " << angle << " seed " << seed << ": " << Summary(r);
      EXPECT_LT(r.mot.rmse_m, r.raw_rmse_m) << Summary(r);
      total_switches += r.mot.id_switches;
      worst_mota = std::min(worst_mota, r.mot.mota);
      worst_idf1 = std::min(worst_idf1, r.identity.idf1);
    }
  }
  std::cout << "[crossing 5 angles x 10 seeds] id switches " << total_switches << " worst MOTA "
            << worst_mota << " worst IDF1 " << worst_idf1 << "\n";
}

TEST(CrossingTest, ConstantAccelerationModelAlsoKeepsIds) {
  TrackerOptions to;
  to.motion_model = MotionModel::kConstantAcceleration;
  std::int64_t total_switches = 0;
  for (double angle : {30.0, 90.0, 150.0}) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      SyntheticStreamOptions so = StreamOptions(seed * 7 + static_cast<int>(angle));
      so.duration_s = 20.0;
      auto targets = CrossingScenario(angle, so.duration_s, 8.0, 0.3, seed);
      AddBirdAndGhost(3.0 + 0.3 * seed, 0.2, seed, &targets);
      const RunResult r = RunScenario(targets, so, to);
      EXPECT_EQ(r.mot.id_switches, 0)
          << "angle " << angle << " seed " << seed << ": " << Summary(r);
      EXPECT_GE(r.mot.mota, 0.95) << Summary(r);
      EXPECT_GE(r.identity.idf1, 0.95) << Summary(r);
      EXPECT_LT(r.mot.rmse_m, r.raw_rmse_m) << Summary(r);
      total_switches += r.mot.id_switches;
    }
  }
  std::cout << "[crossing CA model, 3 angles x 5 seeds] id switches " << total_switches << "\n";
}

// With the score rule and with a fast 4-of-5 rule: in seed 2 a clutter
// point re-acquires the coasting track at 9.9 s and pulls it 1.3 m off, the
// drone's own points then fall outside its gate and start a new track; a
// fast rule confirms that one while the old track still coasts, and only
// the hand-back to the coasting track (its state before the re-acquiring
// point) keeps the id.
class BlackoutTest : public ::testing::TestWithParam<TrackerOptions::Confirmation> {};

TEST_P(BlackoutTest, DroneMissedForOneSecondRejoinsItsOwnTrack) {
  TrackerOptions to;
  to.confirmation = GetParam();
  to.confirm_hits = 4;
  to.confirm_window = 5;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SyntheticStreamOptions so = StreamOptions(seed + 500);
    so.duration_s = 14.0;
    auto targets = SwarmScenario(3, so.duration_s, 8.0, 0.6, seed);
    targets[0].blackouts.push_back({9.0, 10.0});  // after the crossing
    const RunResult r = RunScenario(targets, so, to);
    // The ids reported near drone 1 before and after the gap.
    std::set<TrackId> before, after;
    for (size_t f = 0; f < r.frames.size(); ++f) {
      const double t = NsToSeconds(r.frames[f].time);
      Eigen::Vector3d truth = Eigen::Vector3d::Zero();
      for (const auto& s : r.frames[f].truth)
        if (s.id == 1) truth = s.position;
      for (const auto& s : r.reported[f]) {
        if ((s.position - truth).norm() > kMatchThresholdM) continue;
        if (t > 8.0 && t < 9.0) before.insert(s.id);
        if (t > 10.3 && t < 13.0) after.insert(s.id);
      }
    }
    ASSERT_EQ(before.size(), 1u) << "seed " << seed;
    EXPECT_EQ(after, before) << "seed " << seed << ": " << Summary(r);
    EXPECT_EQ(r.mot.id_switches, 0) << "seed " << seed << ": " << Summary(r);
  }
}
INSTANTIATE_TEST_SUITE_P(Rules, BlackoutTest,
                         ::testing::Values(TrackerOptions::Confirmation::kScore,
                                           TrackerOptions::Confirmation::kMOfN));

TEST(FalseTargetTest, BirdAndStaticGhostAreNeverReported) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    SyntheticStreamOptions so = StreamOptions(seed + 900);
    so.duration_s = 10.0;
    auto targets = CrossingScenario(90.0, so.duration_s, 8.0, 0.3, seed);
    AddBirdAndGhost(4.0, 0.2, seed, &targets);
    const SyntheticTarget bird = targets[2], ghost = targets[3];
    ASSERT_EQ(bird.kind, SyntheticKind::kBird);
    ASSERT_EQ(ghost.kind, SyntheticKind::kGhost);
    const RunResult r = RunScenario(targets, so);
    int near_bird = 0, near_ghost = 0;
    for (size_t f = 0; f < r.frames.size(); ++f) {
      const double t = NsToSeconds(r.frames[f].time);
      for (const auto& s : r.reported[f]) {
        if (t >= bird.start_s && t <= bird.end_s + 1.0 &&
            (s.position - bird.trajectory.PositionAt(t)).norm() < 3.0)
          ++near_bird;
        if ((s.position - ghost.trajectory.origin).norm() < 3.0) ++near_ghost;
      }
    }
    EXPECT_EQ(near_bird, 0) << "seed " << seed;
    EXPECT_EQ(near_ghost, 0) << "seed " << seed;
  }
}

}  // namespace
}  // namespace skywatch
