// Per-camera pixel noise and false-candidate rate (docs/localization.md):
// the estimators alone, and the Localizer's online estimates on synthetic
// scenes whose pixel noise is three times the configured prior.
#include "engine/localization/pixel_noise_estimator.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <stdexcept>

#include "engine/localization/false_candidate_rate.h"
#include "engine/localization/localizer.h"
#include "engine/localization/testing/synthetic_scene.h"

namespace skywatch {
namespace {

TEST(PixelNoiseEstimator, StartsAtThePriorAndFindsEachCamerasSigmaDespiteOutliers) {
  PixelNoiseEstimator e(2, 0.5);
  EXPECT_DOUBLE_EQ(e.SigmaPx(0), 0.5);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01(0, 1);
  std::bernoulli_distribution outlier(0.05);
  // Residuals of views with 1 and 1.5 degrees of freedom (k |r|^2 / sigma^2
  // ~ chi-square(k) approximated by k * (n01^2 + n01^2) / 2); camera 0 at
  // 1.5 px with 5 % gross outliers (40 px), camera 1 at 0.3 px.
  for (int i = 0; i < 1000; ++i) {
    const double k = i % 2 ? 1.0 : 1.5;
    const double chi2 = k * (std::pow(n01(rng), 2) + std::pow(n01(rng), 2)) / 2;
    e.Observe(0, outlier(rng) ? 1600.0 : chi2 * 1.5 * 1.5, k);
    e.Observe(1, chi2 * 0.3 * 0.3, k);
  }
  EXPECT_NEAR(e.SigmaPx(0), 1.5, 0.25);  // clipped outliers: bounded influence
  EXPECT_NEAR(e.SigmaPx(1), 0.3, 0.05);
  for (int i = 0; i < 1000; ++i) e.Observe(1, 0.0, 1.0);  // only the prior's share is left
  EXPECT_LT(e.SigmaPx(1), 0.21);
  EXPECT_GE(e.SigmaPx(1), PixelNoiseOptions().min_sigma_px);
  const double before = e.SigmaPx(1);
  e.Observe(1, 4.0, 0.0);  // no degree of freedom: ignored
  EXPECT_DOUBLE_EQ(e.SigmaPx(1), before);
  EXPECT_THROW(e.Observe(2, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(PixelNoiseEstimator(2, 0.0), std::invalid_argument);
  PixelNoiseOptions bad;
  bad.max_sigma_px = 0.1;
  EXPECT_THROW(PixelNoiseEstimator(2, 0.5, bad), std::invalid_argument);
}

TEST(FalseCandidateRateEstimator, FollowsTheMeanCountPerFrameSet) {
  FalseCandidateRateEstimator e(2, 0.2);
  EXPECT_DOUBLE_EQ(e.Rate(0), 0.2);
  for (int i = 0; i < 500; ++i) e.Observe({i % 2 ? 3 : 1, 0});
  EXPECT_NEAR(e.Rate(0), 2.0, 0.1);
  EXPECT_LT(e.Rate(1), 0.01);  // the prior's share of ~100 discounted frame sets
  EXPECT_THROW(e.Observe({1}), std::invalid_argument);
  EXPECT_THROW(FalseCandidateRateEstimator(2, -1.0), std::invalid_argument);
}

struct NoiseRun {
  std::vector<double> sigma;
  int two_view_targets = 0, two_view_points = 0, points = 0, true_points = 0;
};

// Synthetic frames (4 cameras, 10 % misses, 2 clutter candidates per camera)
// with pixel noise `true_sigma`; the localiser's prior is 0.5 px, its floor
// too unless `floor` is false.
NoiseRun LocalizeWithNoise(double true_sigma, int frames, bool estimate, bool floor = true) {
  testing::SyntheticRigOptions rig_options;
  rig_options.num_cameras = 4;
  const Rig rig = testing::MakeFisheyeRig(rig_options, 11);
  testing::SyntheticSceneOptions scene;
  scene.pixel_sigma_px = true_sigma;
  LocalizerOptions options;
  options.estimate_pixel_sigma = estimate;
  options.pixel_sigma_is_floor = floor;
  Localizer localizer(rig, options);
  std::mt19937_64 rng(5);
  NoiseRun run;
  for (int f = 0; f < frames; ++f) {
    const testing::SyntheticFrame frame = testing::MakeFrame(rig, scene, &rng);
    const auto points = localizer.Localize(frame.candidates);
    if (f < frames / 2) continue;  // after the first half: settled
    std::vector<int> views(frame.targets.size(), 0);
    for (std::size_t c = 0; c < frame.sources.size(); ++c)
      for (int s : frame.sources[c])
        if (s >= 0) ++views[s];
    for (int v : views) run.two_view_targets += v == 2;
    for (const LocalizedPoint& p : points) {
      ++run.points;
      int source = -2;
      for (const ViewRef& v : p.views) {
        const int s = frame.sources[v.camera_index][v.candidate_index];
        source = source == -2 || source == s ? s : -1;
      }
      if (source >= 0) {
        ++run.true_points;
        if (views[source] == 2) ++run.two_view_points;
      }
    }
  }
  run.sigma = localizer.PixelSigmas();
  return run;
}

TEST(LocalizerPixelNoise, ConvergesToTheTrueNoiseAndKeepsTheTargets) {
  const NoiseRun fixed = LocalizeWithNoise(1.5, 200, false);
  const NoiseRun estimated = LocalizeWithNoise(1.5, 200, true);
  const NoiseRun nominal = LocalizeWithNoise(0.5, 200, true);
  std::printf(
      "true 1.5 px, prior 0.5: sigma %.2f %.2f %.2f %.2f; true points %d (fixed 0.5: %d) of "
      "%d; two-view %d (fixed: %d) of %d; false %d (fixed: %d)\n",
      estimated.sigma[0], estimated.sigma[1], estimated.sigma[2], estimated.sigma[3],
      estimated.true_points, fixed.true_points, estimated.points, estimated.two_view_points,
      fixed.two_view_points, estimated.two_view_targets, estimated.points - estimated.true_points,
      fixed.points - fixed.true_points);
  std::printf("true 0.5 px: sigma %.2f %.2f %.2f %.2f\n", nominal.sigma[0], nominal.sigma[1],
              nominal.sigma[2], nominal.sigma[3]);
  // Within 20 %: only points that passed the gate are evidence, which
  // truncates the residuals while the estimate is still low.
  for (double s : estimated.sigma) EXPECT_NEAR(s, 1.5, 0.3);
  for (double s : nominal.sigma) EXPECT_NEAR(s, 0.5, 0.07);
  EXPECT_GT(estimated.true_points, fixed.true_points * 1.2);
  EXPECT_LE(estimated.points - estimated.true_points, 0.02 * estimated.points);
}

// Sharper cameras than the configured sigma: by default the estimate stays
// at it (the floor, docs/localization.md); without the floor it finds them.
TEST(LocalizerPixelNoise, TheConfiguredSigmaIsTheFloorUnlessDisabled) {
  const NoiseRun floored = LocalizeWithNoise(0.25, 200, true);
  const NoiseRun free = LocalizeWithNoise(0.25, 200, true, false);
  std::printf("true 0.25 px, prior 0.5: floored %.2f %.2f %.2f %.2f, free %.2f %.2f %.2f %.2f\n",
              floored.sigma[0], floored.sigma[1], floored.sigma[2], floored.sigma[3], free.sigma[0],
              free.sigma[1], free.sigma[2], free.sigma[3]);
  for (double s : floored.sigma) EXPECT_DOUBLE_EQ(s, 0.5);
  // High by the prior's share: 20 dof of 0.5 px against ~120 discounted dof
  // of 0.25 px give sqrt((20 * 0.25 + 120 * 0.0625) / 140) = 0.30 px.
  for (double s : free.sigma) EXPECT_NEAR(s, 0.28, 0.05);
}

}  // namespace
}  // namespace skywatch
