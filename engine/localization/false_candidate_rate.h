#pragma once
// Online estimate of each camera's rate of false candidates
// (docs/localization.md, "False-candidate rate"): the candidates per frame
// set that no located point explains (clutter, birds, targets only this
// camera sees). An upper bound of the clutter rate, which is what the
// negative-evidence test of two-view points weighs: a chance two-view
// coincidence needs a free candidate in each of its two cameras.
//
// Per camera, the discounted mean of the count per frame set, with a prior
// (the configured rate) worth `prior_weight` frame sets, clamped to
// [min_rate, max_rate]; with no frame set yet it is the prior.
#include <vector>

#include "engine/localization/discounted_mean.h"

namespace skywatch {

struct FalseCandidateRateOptions {
  double prior_weight = 5.0;  // frame sets
  double forgetting = 0.99;   // per frame set, in (0, 1]
  double min_rate = 0.002;
  double max_rate = 100.0;

  void Check() const;  // throws std::invalid_argument naming the field
};

class FalseCandidateRateEstimator {
 public:
  FalseCandidateRateEstimator() = default;
  // `prior` >= 0 candidates per frame set; throws std::invalid_argument on
  // bad options.
  FalseCandidateRateEstimator(int num_cameras, double prior,
                              const FalseCandidateRateOptions& options = {});

  // One frame set: `unexplained[c]` candidates of camera c were in no point.
  void Observe(const std::vector<int>& unexplained);

  double Rate(int camera) const;
  std::vector<double> Rates() const;
  int num_cameras() const { return static_cast<int>(count_.size()); }

 private:
  FalseCandidateRateOptions options_;
  double prior_ = 0.2;
  std::vector<DiscountedMean> count_;  // per camera: candidates over frame sets
};

}  // namespace skywatch
