#include "engine/localization/miss_rate_estimator.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace skywatch {

void MissRateOptions::Check() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("MissRateOptions." + what);
  };
  if (!(prior_weight > 0)) fail("prior_weight must be positive");
  if (!(forgetting > 0 && forgetting <= 1)) fail("forgetting must be in (0, 1]");
  if (!(min_probability >= 0 && min_probability <= max_probability && max_probability <= 1))
    fail("min_probability and max_probability must satisfy 0 <= min <= max <= 1");
}

MissRateEstimator::MissRateEstimator(int num_cameras, double prior, const MissRateOptions& options)
    : options_(options), prior_(prior) {
  options_.Check();
  if (!(prior >= 0 && prior <= 1))
    throw std::invalid_argument("MissRateEstimator: prior must be in [0, 1]");
  if (num_cameras < 0) throw std::invalid_argument("MissRateEstimator: negative camera count");
  miss_.assign(num_cameras, DiscountedMean());
}

void MissRateEstimator::Observe(int camera, bool hit) {
  if (camera < 0 || camera >= num_cameras())
    throw std::invalid_argument("MissRateEstimator::Observe: camera " + std::to_string(camera) +
                                " out of range");
  miss_[camera].Add(hit ? 0.0 : 1.0, 1.0, options_.forgetting);
}

double MissRateEstimator::MissProbability(int camera) const {
  if (camera < 0 || camera >= num_cameras() || miss_[camera].empty()) return prior_;
  return std::clamp(miss_[camera].Mean(prior_, options_.prior_weight), options_.min_probability,
                    options_.max_probability);
}

std::vector<double> MissRateEstimator::MissProbabilities() const {
  std::vector<double> out(miss_.size());
  for (int c = 0; c < num_cameras(); ++c) out[c] = MissProbability(c);
  return out;
}

}  // namespace skywatch
