#pragma once
// Online estimate of each camera's miss probability (docs/localization.md,
// "Per-camera miss rate"): the share of the times a camera should have seen
// a tracked target and reported nothing in the target's gate.
//
// Per camera, a Beta prior centred on the configured miss probability with
// `prior_weight` pseudo-observations, plus the observed hits and misses
// discounted by `forgetting` per observation (an exponential window of about
// 1 / (1 - forgetting) observations). The estimate is the posterior mean,
// clamped to [min_probability, max_probability]; with no observation yet it
// is the prior itself.
#include <vector>

#include "engine/localization/discounted_mean.h"

namespace skywatch {

struct MissRateOptions {
  double prior_weight = 20.0;  // pseudo-observations of the prior
  double forgetting = 0.995;   // per observation, in (0, 1]
  double min_probability = 0.02;
  double max_probability = 0.6;

  void Check() const;  // throws std::invalid_argument naming the field
};

class MissRateEstimator {
 public:
  MissRateEstimator() = default;
  // `prior` in [0, 1]; throws std::invalid_argument on bad options.
  MissRateEstimator(int num_cameras, double prior,
                    const MissRateOptions& options = MissRateOptions());

  // Camera `camera` should have seen a target: it reported one (hit) or not.
  void Observe(int camera, bool hit);

  double MissProbability(int camera) const;
  std::vector<double> MissProbabilities() const;
  int num_cameras() const { return static_cast<int>(miss_.size()); }

 private:
  MissRateOptions options_;
  double prior_ = 0.1;
  std::vector<DiscountedMean> miss_;  // per camera: misses over observations
};

}  // namespace skywatch
