#include "engine/localization/pixel_noise_estimator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skywatch {

void PixelNoiseOptions::Check() const {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("PixelNoiseOptions." + what);
  };
  if (!(prior_weight > 0) || !std::isfinite(prior_weight))
    fail("prior_weight must be positive and finite");
  if (!(forgetting > 0 && forgetting <= 1)) fail("forgetting must be in (0, 1]");
  if (!(clip_sigmas > 0)) fail("clip_sigmas must be positive");
  if (!(min_sigma_px > 0 && min_sigma_px <= max_sigma_px && std::isfinite(max_sigma_px)))
    fail("min_sigma_px and max_sigma_px must satisfy 0 < min <= max < inf");
}

PixelNoiseEstimator::PixelNoiseEstimator(int num_cameras, double prior_sigma_px,
                                         const PixelNoiseOptions& options)
    : options_(options), prior_(prior_sigma_px) {
  options_.Check();
  if (!(prior_sigma_px > 0) || !std::isfinite(prior_sigma_px))
    throw std::invalid_argument("PixelNoiseEstimator: prior sigma must be positive and finite");
  if (num_cameras < 0) throw std::invalid_argument("PixelNoiseEstimator: negative camera count");
  variance_.assign(num_cameras, DiscountedMean());
}

void PixelNoiseEstimator::Observe(int camera, double squared_residual_px2, double dof) {
  if (camera < 0 || camera >= num_cameras())
    throw std::invalid_argument("PixelNoiseEstimator::Observe: camera " + std::to_string(camera) +
                                " out of range");
  if (!(dof > 0) || !std::isfinite(dof) || !std::isfinite(squared_residual_px2)) return;
  const double sigma = SigmaPx(camera);
  const double clip = options_.clip_sigmas * options_.clip_sigmas * dof * sigma * sigma;
  variance_[camera].Add(std::clamp(squared_residual_px2, 0.0, clip), dof, options_.forgetting);
}

double PixelNoiseEstimator::SigmaPx(int camera) const {
  if (camera < 0 || camera >= num_cameras() || variance_[camera].empty()) return prior_;
  const double variance = variance_[camera].Mean(prior_ * prior_, options_.prior_weight);
  return std::clamp(std::sqrt(variance), options_.min_sigma_px, options_.max_sigma_px);
}

std::vector<double> PixelNoiseEstimator::SigmasPx() const {
  std::vector<double> out(variance_.size());
  for (int c = 0; c < num_cameras(); ++c) out[c] = SigmaPx(c);
  return out;
}

}  // namespace skywatch
