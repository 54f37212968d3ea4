#include "engine/geometry/ransac.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <random>

namespace skywatch {
namespace {

// 2D line n . p = d with |n| = 1; least squares (total) for > 2 samples.
struct LineEstimator {
  using Sample = Eigen::Vector2d;
  using Model = Eigen::Vector3d;  // (nx, ny, d)
  static constexpr int kMinNumSamples = 2;

  std::vector<Model> Estimate(const std::vector<Sample>& s) const {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : s) mean += p;
    mean /= static_cast<double>(s.size());
    Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
    for (const auto& p : s) scatter += (p - mean) * (p - mean).transpose();
    // Principal direction of the 2x2 scatter in closed form; n is normal to it.
    const double angle = 0.5 * std::atan2(2 * scatter(0, 1), scatter(0, 0) - scatter(1, 1));
    const Eigen::Vector2d n(-std::sin(angle), std::cos(angle));
    if (!n.allFinite()) return {};
    return {Model(n.x(), n.y(), n.dot(mean))};
  }
  void Residuals(const std::vector<Sample>& data, const Model& m,
                 std::vector<double>* residuals) const {
    residuals->resize(data.size());
    for (std::size_t i = 0; i < data.size(); ++i)
      (*residuals)[i] = std::abs(m.head<2>().dot(data[i]) - m.z());
  }
};

struct LineData {
  std::vector<Eigen::Vector2d> points;
  std::vector<char> is_inlier;
};

LineData MakeLine(int inliers, int outliers, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  LineData d;
  for (int i = 0; i < inliers; ++i) {  // y = 0.5 x + 1
    const double x = u(rng);
    d.points.emplace_back(x + noise(rng), 0.5 * x + 1.0 + noise(rng));
    d.is_inlier.push_back(1);
  }
  for (int i = 0; i < outliers; ++i) {
    d.points.emplace_back(u(rng), u(rng));
    d.is_inlier.push_back(0);
  }
  return d;
}

TEST(Ransac, FindsLineAmongSixtyPercentOutliers) {
  const LineData d = MakeLine(80, 120, 3);
  RansacOptions options;
  options.max_error = 0.05;
  options.seed = 11;
  const auto report = Ransac<LineEstimator>(options).Estimate(d.points);
  ASSERT_TRUE(report.success);
  // The true line y = 0.5x + 1: normal ~ (-0.5, 1)/|.|, d = 1/|.|.
  const Eigen::Vector3d truth = Eigen::Vector3d(-0.5, 1.0, 1.0) / std::hypot(0.5, 1.0);
  const Eigen::Vector3d m = report.model.y() * truth.y() > 0 ? report.model : -report.model;
  EXPECT_NEAR((m - truth).norm(), 0.0, 5e-3);
  int wrong = 0;
  for (std::size_t i = 0; i < d.points.size(); ++i)
    wrong += report.inlier_mask[i] != d.is_inlier[i];
  EXPECT_LE(wrong, 2);  // a random outlier may fall within 0.05 of the line
  EXPECT_GE(report.num_inliers, 79);
  EXPECT_LT(report.num_trials, options.max_num_trials);
}

TEST(Ransac, SameSeedSameResultAndTooFewSamplesFail) {
  const LineData d = MakeLine(30, 30, 5);
  RansacOptions options;
  options.max_error = 0.05;
  options.seed = 1;
  options.refit_on_inliers = false;
  const auto a = Ransac<LineEstimator>(options).Estimate(d.points);
  const auto b = Ransac<LineEstimator>(options).Estimate(d.points);
  EXPECT_EQ(a.num_trials, b.num_trials);
  EXPECT_EQ(a.inlier_mask, b.inlier_mask);
  EXPECT_EQ(a.model, b.model);
  EXPECT_FALSE(Ransac<LineEstimator>(options).Estimate({Eigen::Vector2d(0, 0)}).success);
}

TEST(Ransac, MinInlierRatioAndOptionChecks) {
  const LineData d = MakeLine(10, 90, 8);
  RansacOptions options;
  options.max_error = 0.05;
  options.min_inlier_ratio = 0.5;
  EXPECT_FALSE(Ransac<LineEstimator>(options).Estimate(d.points).success);
  options.max_error = -1;
  EXPECT_THROW(Ransac<LineEstimator>{options}, std::invalid_argument);
  EXPECT_EQ(Ransac<LineEstimator>::RequiredTrials(1.0, 2, 0.99), 1);
  EXPECT_EQ(Ransac<LineEstimator>::RequiredTrials(0.5, 2, 0.99), 17);  // log(.01)/log(.75)
  // A first model with almost no inliers must not end the search (log1p).
  EXPECT_EQ(Ransac<LineEstimator>::RequiredTrials(1e-6, 8, 0.99), std::numeric_limits<int>::max());
  EXPECT_GT(Ransac<LineEstimator>::RequiredTrials(1e-2, 5, 0.99), 1000000);
}

}  // namespace
}  // namespace skywatch
