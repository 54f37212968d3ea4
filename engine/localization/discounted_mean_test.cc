#include "engine/localization/discounted_mean.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/localization/false_candidate_rate.h"

namespace skywatch {
namespace {

TEST(DiscountedMean, IsThePriorShrunkMeanOfDecayedObservations) {
  DiscountedMean m;
  EXPECT_TRUE(m.empty());
  EXPECT_DOUBLE_EQ(m.Mean(0.3, 10.0), 0.3);  // no observation: the prior
  // Values 1, 0, 4 with weights 1, 1, 2 and forgetting 0.5: the first
  // observation counts 0.25, the second 0.5, the last 1.
  m.Add(1.0, 1.0, 0.5);
  m.Add(0.0, 1.0, 0.5);
  m.Add(4.0, 2.0, 0.5);
  EXPECT_FALSE(m.empty());
  const double sum = 0.25 * 1.0 + 0.5 * 0.0 + 4.0, weight = 0.25 + 0.5 + 2.0;
  EXPECT_DOUBLE_EQ(m.weight(), weight);
  EXPECT_DOUBLE_EQ(m.Mean(0.3, 10.0), (10.0 * 0.3 + sum) / (10.0 + weight));
  // Without forgetting, many observations outweigh any prior.
  DiscountedMean n;
  for (int i = 0; i < 100000; ++i) n.Add(2.0, 1.0, 1.0);
  EXPECT_NEAR(n.Mean(0.0, 5.0), 2.0, 2e-4);
}

TEST(FalseCandidateRate, ConvergesToTheObservedRateAndForgetsTheOldOne) {
  FalseCandidateRateOptions options;
  options.prior_weight = 5.0;
  options.forgetting = 0.99;
  FalseCandidateRateEstimator rate(2, 0.2, options);
  EXPECT_DOUBLE_EQ(rate.Rate(0), 0.2);
  // After many frame sets the observations weigh a window of
  // 1 / (1 - forgetting) = 100 frame sets against the prior's 5.
  const double window = 1.0 / (1.0 - options.forgetting);
  auto steady = [&](double observed) { return (5.0 * 0.2 + observed * window) / (5.0 + window); };
  for (int i = 0; i < 2000; ++i) rate.Observe({3, 0});
  EXPECT_NEAR(rate.Rate(0), steady(3.0), 1e-6);
  EXPECT_NEAR(rate.Rate(1), steady(0.0), 1e-6);  // nothing unexplained: the prior fades to 1/21
  for (int i = 0; i < 2000; ++i) rate.Observe({1, 0});
  EXPECT_NEAR(rate.Rate(0), steady(1.0), 1e-6);  // the rate of 3 is forgotten
  EXPECT_THROW(rate.Observe({1}), std::invalid_argument);
}

}  // namespace
}  // namespace skywatch
