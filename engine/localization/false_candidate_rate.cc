#include "engine/localization/false_candidate_rate.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skywatch {

void FalseCandidateRateOptions::Check() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("FalseCandidateRateOptions." + what);
  };
  if (!(prior_weight > 0) || !std::isfinite(prior_weight))
    fail("prior_weight must be positive and finite");
  if (!(forgetting > 0 && forgetting <= 1)) fail("forgetting must be in (0, 1]");
  if (!(min_rate > 0 && min_rate <= max_rate && std::isfinite(max_rate)))
    fail("min_rate and max_rate must satisfy 0 < min <= max < inf");
}

FalseCandidateRateEstimator::FalseCandidateRateEstimator(int num_cameras, double prior,
                                                         const FalseCandidateRateOptions& options)
    : options_(options), prior_(prior) {
  options_.Check();
  if (!(prior >= 0) || !std::isfinite(prior))
    throw std::invalid_argument("FalseCandidateRateEstimator: prior must be finite and >= 0");
  if (num_cameras < 0)
    throw std::invalid_argument("FalseCandidateRateEstimator: negative camera count");
  count_.assign(num_cameras, DiscountedMean());
}

void FalseCandidateRateEstimator::Observe(const std::vector<int>& unexplained) {
  if (static_cast<int>(unexplained.size()) != num_cameras())
    throw std::invalid_argument(
        "FalseCandidateRateEstimator::Observe: " + std::to_string(unexplained.size()) +
        " counts for " + std::to_string(num_cameras()) + " cameras");
  for (int c = 0; c < num_cameras(); ++c)
    count_[c].Add(std::max(0, unexplained[c]), 1.0, options_.forgetting);
}

double FalseCandidateRateEstimator::Rate(int camera) const {
  if (camera < 0 || camera >= num_cameras() || count_[camera].empty()) return prior_;
  return std::clamp(count_[camera].Mean(prior_, options_.prior_weight), options_.min_rate,
                    options_.max_rate);
}

std::vector<double> FalseCandidateRateEstimator::Rates() const {
  std::vector<double> out(count_.size());
  for (int c = 0; c < num_cameras(); ++c) out[c] = Rate(c);
  return out;
}

}  // namespace skywatch
