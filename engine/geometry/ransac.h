#pragma once
// One generic, seedable RANSAC (after COLMAP's Ransac<Estimator>).
//
// An Estimator is a class with
//   using Sample = ...;                 // one data point
//   using Model = ...;
//   static constexpr int kMinNumSamples = ...;
//   // Models from kMinNumSamples samples (possibly several, possibly none).
//   // When options.refit_on_inliers is set it is also called with all
//   // inliers (more than kMinNumSamples samples): it must then return the
//   // least-squares model, or nothing.
//   std::vector<Model> Estimate(const std::vector<Sample>& samples) const;
//   // One residual per sample, in the unit of RansacOptions::max_error.
//   void Residuals(const std::vector<Sample>& data, const Model& model,
//                  std::vector<double>* residuals) const;
//
// A sample is an inlier when residual <= max_error. The best model has the
// most inliers (ties: the smaller sum of inlier residuals). The number of
// trials adapts to the inlier ratio found so far (confidence).
//
//   Ransac<LineEstimator> ransac(options);
//   const auto report = ransac.Estimate(points);
//   if (report.success) use(report.model, report.inlier_mask);
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace skywatch {

struct RansacOptions {
  double max_error = 1.0;     // inlier threshold on the estimator's residual
  double confidence = 0.999;  // of having drawn one all-inlier sample
  int min_num_trials = 0;
  int max_num_trials = 10000;
  double min_inlier_ratio = 0.0;  // success needs at least this inlier ratio
  bool refit_on_inliers = true;   // final Estimate() on all inliers
  std::uint64_t seed = 0;         // same seed, same data -> same result

  void Check() const {
    auto fail = [](const std::string& what) {
      throw std::invalid_argument("RansacOptions." + what);
    };
    if (!(max_error > 0) || !std::isfinite(max_error)) fail("max_error must be positive");
    if (!(confidence > 0 && confidence < 1)) fail("confidence must be in (0, 1)");
    if (min_num_trials < 0) fail("min_num_trials must be >= 0");
    if (max_num_trials < 1 || max_num_trials < min_num_trials)
      fail("max_num_trials must be >= max(1, min_num_trials)");
    if (!(min_inlier_ratio >= 0 && min_inlier_ratio <= 1))
      fail("min_inlier_ratio must be in [0, 1]");
  }
};

template <typename Model>
struct RansacReport {
  bool success = false;
  int num_trials = 0;
  int num_inliers = 0;
  std::vector<char> inlier_mask;  // one per sample, 1 = inlier of `model`
  Model model{};
};

template <typename Estimator>
class Ransac {
 public:
  using Sample = typename Estimator::Sample;
  using Model = typename Estimator::Model;
  using Report = RansacReport<Model>;

  explicit Ransac(const RansacOptions& options, Estimator estimator = Estimator())
      : options_(options), estimator_(std::move(estimator)) {
    options_.Check();
  }

  // Number of trials needed to draw one all-inlier minimal sample with the
  // given confidence.
  static int RequiredTrials(double inlier_ratio, int sample_size, double confidence) {
    const double p_good = std::pow(inlier_ratio, sample_size);
    if (p_good <= 0) return std::numeric_limits<int>::max();
    if (p_good >= 1) return 1;
    // log1p: for a tiny p_good, log(1 - p_good) rounds to 0 and the trial
    // count would come out as -inf (RANSAC then stopped after one trial).
    const double denom = std::log1p(-p_good);
    const double n = std::log(1 - confidence) / denom;
    if (!(denom < 0) || !std::isfinite(n) || n >= std::numeric_limits<int>::max()) {
      return std::numeric_limits<int>::max();
    }
    return static_cast<int>(std::ceil(n));
  }

  Report Estimate(const std::vector<Sample>& data) const {
    Report report;
    const int n = static_cast<int>(data.size());
    const int k = Estimator::kMinNumSamples;
    report.inlier_mask.assign(n, 0);
    if (n < k) return report;

    std::mt19937_64 rng(options_.seed);
    std::vector<int> indices(n);
    std::iota(indices.begin(), indices.end(), 0);
    std::vector<Sample> subset(k);
    std::vector<double> residuals;

    int best_inliers = -1;
    double best_score = std::numeric_limits<double>::infinity();
    std::optional<Model> best_model;
    int needed = options_.max_num_trials;
    int trial = 0;
    for (; trial < options_.max_num_trials; ++trial) {
      if (trial >= options_.min_num_trials && trial >= needed) break;
      // Partial Fisher-Yates: the first k indices are a uniform sample.
      for (int i = 0; i < k; ++i) {
        std::uniform_int_distribution<int> pick(i, n - 1);
        std::swap(indices[i], indices[pick(rng)]);
        subset[i] = data[indices[i]];
      }
      for (const Model& model : estimator_.Estimate(subset)) {
        int inliers = 0;
        double score = 0.0;
        Score(data, model, &residuals, &inliers, &score);
        if (inliers > best_inliers || (inliers == best_inliers && score < best_score)) {
          best_inliers = inliers;
          best_score = score;
          best_model = model;
          needed = RequiredTrials(static_cast<double>(inliers) / n, k, options_.confidence);
        }
      }
    }
    report.num_trials = trial;
    if (!best_model) return report;

    if (options_.refit_on_inliers && best_inliers > k) {
      estimator_.Residuals(data, *best_model, &residuals);
      std::vector<Sample> inlier_samples;
      for (int i = 0; i < n; ++i)
        if (residuals[i] <= options_.max_error) inlier_samples.push_back(data[i]);
      for (const Model& model : estimator_.Estimate(inlier_samples)) {
        int inliers = 0;
        double score = 0.0;
        Score(data, model, &residuals, &inliers, &score);
        if (inliers >= best_inliers) {
          best_inliers = inliers;
          best_model = model;
        }
      }
    }
    estimator_.Residuals(data, *best_model, &residuals);
    int count = 0;
    for (int i = 0; i < n; ++i) {
      report.inlier_mask[i] = residuals[i] <= options_.max_error ? 1 : 0;
      count += report.inlier_mask[i];
    }
    report.num_inliers = count;
    report.model = *best_model;
    report.success = count >= k && count >= options_.min_inlier_ratio * n;
    return report;
  }

 private:
  void Score(const std::vector<Sample>& data, const Model& model, std::vector<double>* residuals,
             int* inliers, double* score) const {
    estimator_.Residuals(data, model, residuals);
    for (double r : *residuals) {
      if (r <= options_.max_error) {
        ++*inliers;
        *score += r;
      }
    }
  }

  RansacOptions options_;
  Estimator estimator_;
};

}  // namespace skywatch
