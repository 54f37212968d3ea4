#pragma once
// Online estimate of each camera's pixel noise (docs/localization.md,
// "Per-camera pixel noise"): the standard deviation per axis of a
// candidate's position, from the reprojection residuals of the points the
// camera took part in.
//
// A view of a point triangulated from n views leaves a residual r (pixels)
// with k = 2 - tr(H_ii) degrees of freedom (H the hat matrix of the point's
// least squares; the k of a point's views add up to 2n - 3), so
// E|r|^2 = k sigma^2. Per camera, the estimate is the pooled variance
//   sigma^2 = (w sigma_0^2 + sum_j min(|r_j|^2, c^2 k_j sigma^2)) / (w + sum_j k_j)
// over the observations j discounted by `forgetting` each, with the prior
// sigma_0 (the configured pixel sigma) worth `prior_weight` degrees of
// freedom. Each residual is clipped at `clip_sigmas` (c) times the current
// estimate per degree of freedom, so a wrong association moves it by a
// bounded amount (a Huber-type scale estimate: the median is not usable
// here because k differs from view to view, 0.3-2). The result is clamped
// to [min_sigma_px, max_sigma_px]; with no observation yet it is the prior.
#include <vector>

#include "engine/localization/discounted_mean.h"

namespace skywatch {

struct PixelNoiseOptions {
  double prior_weight = 20.0;  // degrees of freedom of the prior
  double forgetting = 0.99;    // per observation, in (0, 1]
  double clip_sigmas = 3.0;
  double min_sigma_px = 0.2;
  double max_sigma_px = 4.0;

  void Check() const;  // throws std::invalid_argument naming the field
};

class PixelNoiseEstimator {
 public:
  PixelNoiseEstimator() = default;
  // `prior_sigma_px` > 0; throws std::invalid_argument on bad options.
  PixelNoiseEstimator(int num_cameras, double prior_sigma_px,
                      const PixelNoiseOptions& options = PixelNoiseOptions());

  // One view of a located point: its squared residual (pixels^2) and its
  // degrees of freedom (TriangulatedPoint::residual_dof). Non-finite or
  // non-positive dof are ignored.
  void Observe(int camera, double squared_residual_px2, double dof);

  double SigmaPx(int camera) const;
  std::vector<double> SigmasPx() const;
  int num_cameras() const { return static_cast<int>(variance_.size()); }

 private:
  PixelNoiseOptions options_;
  double prior_ = 0.5;
  std::vector<DiscountedMean> variance_;  // per camera: squared residuals over dof
};

}  // namespace skywatch
