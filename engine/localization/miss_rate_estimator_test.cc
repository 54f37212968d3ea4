// Per-camera miss-rate estimation (docs/localization.md, "Per-camera miss
// rate"): the estimator alone, and the Localizer's online estimate on
// synthetic scenes where one camera misses 30 % of the targets it sees.
#include "engine/localization/miss_rate_estimator.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <stdexcept>

#include "engine/localization/localizer.h"
#include "engine/localization/testing/synthetic_scene.h"

namespace skywatch {
namespace {

TEST(MissRateEstimator, StartsAtThePriorAndFollowsTheObservedRateWithinItsClamp) {
  MissRateEstimator e(2, 0.1);
  EXPECT_DOUBLE_EQ(e.MissProbability(0), 0.1);
  std::mt19937_64 rng(3);
  std::bernoulli_distribution miss0(0.3), miss1(0.0);
  for (int i = 0; i < 2000; ++i) {
    e.Observe(0, !miss0(rng));
    e.Observe(1, !miss1(rng));
  }
  EXPECT_NEAR(e.MissProbability(0), 0.3, 0.05);
  EXPECT_DOUBLE_EQ(e.MissProbability(1), MissRateOptions().min_probability);
  for (int i = 0; i < 2000; ++i) e.Observe(1, false);
  EXPECT_DOUBLE_EQ(e.MissProbability(1), MissRateOptions().max_probability);
  EXPECT_THROW(e.Observe(2, true), std::invalid_argument);
  EXPECT_THROW(MissRateEstimator(2, 1.5), std::invalid_argument);
  MissRateOptions bad;
  bad.forgetting = 0;
  EXPECT_THROW(MissRateEstimator(2, 0.1, bad), std::invalid_argument);
}

struct MissRun {
  std::vector<double> estimate;
  int two_view_targets = 0, two_view_points = 0;  // true targets detected by exactly 2 cameras
  int false_points = 0;  // whose views are not all of one target (ghosts, clutter)
};

// The miss-rate mechanism alone: no track prior in the negative-evidence
// test (LocalizerOptions::track_prior_odds, tested below).
LocalizerOptions WithoutTrackPrior(bool estimate) {
  LocalizerOptions options;
  options.estimate_miss_probability = estimate;
  options.track_prior_odds = 1.0;
  return options;
}

// Synthetic frames with per-camera miss rates `miss`; the predictions are
// the true targets (what confirmed tracks give the localiser).
MissRun LocalizeWithMisses(const std::vector<double>& miss, int frames,
                           const LocalizerOptions& options) {
  testing::SyntheticRigOptions rig_options;
  rig_options.num_cameras = static_cast<int>(miss.size());
  const Rig rig = testing::MakeFisheyeRig(rig_options, 11);
  testing::SyntheticSceneOptions scene;
  scene.miss_probability = 0.0;  // applied below, per camera
  scene.bird = false;
  Localizer localizer(rig, options);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u01(0, 1);
  MissRun run;
  for (int f = 0; f < frames; ++f) {
    testing::SyntheticFrame frame = testing::MakeFrame(rig, scene, &rng);
    std::vector<int> views(frame.targets.size(), 0);
    std::vector<std::vector<int>> kept_sources(miss.size());
    for (std::size_t c = 0; c < miss.size(); ++c) {
      std::vector<Eigen::Vector2d> kept;
      for (std::size_t k = 0; k < frame.candidates.pixels[c].size(); ++k) {
        const int source = frame.sources[c][k];
        if (source >= 0 && u01(rng) < miss[c]) continue;
        if (source >= 0) ++views[source];
        kept.push_back(frame.candidates.pixels[c][k]);
        kept_sources[c].push_back(source);
      }
      frame.candidates.pixels[c] = kept;
    }
    std::vector<PredictedTarget> predictions;
    for (const Eigen::Vector3d& x : frame.targets) {
      PredictedTarget t;
      t.position_in_world = x;
      t.covariance = Eigen::Matrix3d::Identity() * 0.25;
      predictions.push_back(t);
    }
    const auto points = localizer.Localize(frame.candidates, predictions);
    if (f < frames / 2) continue;  // count two-view recall once the estimate has settled
    for (const LocalizedPoint& p : points) {
      const int source = kept_sources[p.views[0].camera_index][p.views[0].candidate_index];
      bool one_target = source >= 0;
      for (const auto& v : p.views)
        one_target = one_target && kept_sources[v.camera_index][v.candidate_index] == source;
      run.false_points += !one_target;
    }
    for (std::size_t i = 0; i < frame.targets.size(); ++i) {
      if (views[i] != 2) continue;
      ++run.two_view_targets;
      for (const LocalizedPoint& p : points)
        if (p.NumViews() == 2 && (p.position_in_world - frame.targets[i]).norm() < 1.0)
          ++run.two_view_points;
    }
  }
  run.estimate = localizer.MissProbabilities();
  return run;
}

TEST(LocalizerMissRate, ConvergesToEachCamerasMissRate) {
  const MissRun run = LocalizeWithMisses({0.3, 0.05, 0.05, 0.05}, 300, WithoutTrackPrior(true));
  ASSERT_EQ(run.estimate.size(), 4u);
  EXPECT_NEAR(run.estimate[0], 0.3, 0.06);
  for (int c = 1; c < 4; ++c) EXPECT_NEAR(run.estimate[c], 0.05, 0.03) << "camera " << c;
}

// Every camera misses 30 %: with the fixed prior 0.1 a true target seen by 2
// of the 4 cameras that see it fails the negative-evidence test (0.1^2 <
// 0.02); with the estimates (0.3^2 >= 0.02) it is kept.
TEST(LocalizerMissRate, KeepsTwoViewTargetsOfCamerasThatMissOften) {
  const std::vector<double> miss(4, 0.3);
  const MissRun fixed = LocalizeWithMisses(miss, 200, WithoutTrackPrior(false));
  const MissRun adaptive = LocalizeWithMisses(miss, 200, WithoutTrackPrior(true));
  for (double p : fixed.estimate) EXPECT_DOUBLE_EQ(p, 0.1);
  for (double p : adaptive.estimate) EXPECT_NEAR(p, 0.3, 0.06);
  ASSERT_GT(adaptive.two_view_targets, 50);
  const double fixed_recall = double(fixed.two_view_points) / fixed.two_view_targets;
  const double adaptive_recall = double(adaptive.two_view_points) / adaptive.two_view_targets;
  std::printf("two-view recall: fixed %.3f, estimated %.3f (%d targets)\n", fixed_recall,
              adaptive_recall, adaptive.two_view_targets);
  EXPECT_GT(adaptive_recall, 0.8);  // measured 0.872 (fixed prior: 0.165)
  EXPECT_GT(adaptive_recall, fixed_recall + 0.1);
}

// The track prior: a two-view point inside a prediction's gate has prior
// odds track_prior_odds (50) times a fresh one's, so with the fixed 0.1 and
// every camera missing 30 % a tracked target seen by 2 of the 4 cameras that
// see it is kept (50 * 0.1^2 >= 0.02), where without the prior it was not;
// the clutter coincidences away from the predictions are judged as before,
// so there are no more false points.
TEST(LocalizerMissRate, TrackPriorKeepsTwoViewPointsOfPredictedTargetsOnly) {
  const std::vector<double> miss(4, 0.3);
  LocalizerOptions with_prior;
  with_prior.estimate_miss_probability = false;
  const MissRun without = LocalizeWithMisses(miss, 200, WithoutTrackPrior(false));
  const MissRun with = LocalizeWithMisses(miss, 200, with_prior);
  ASSERT_GT(with.two_view_targets, 50);
  const double recall_without = double(without.two_view_points) / without.two_view_targets;
  const double recall_with = double(with.two_view_points) / with.two_view_targets;
  std::printf(
      "two-view recall (fixed 0.1): without track prior %.3f, with %.3f (%d targets); "
      "false points %d / %d\n",
      recall_without, recall_with, with.two_view_targets, without.false_points, with.false_points);
  EXPECT_GT(recall_with, 0.8);
  EXPECT_GT(recall_with, recall_without + 0.3);
  EXPECT_LE(with.false_points, without.false_points);
}

}  // namespace
}  // namespace skywatch
