#pragma once
// Multi-view triangulation of one 3D point.
//
// 1. Linear: TriangulateBearings() on unit bearings in the world frame and
//    camera centres. It minimises sum_i w_i |b_i x (X - c_i)|^2 (the cross
//    product form of the DLT for bearings, i.e. the squared distances of X
//    to the rays), first with w_i = 1 and then re-weighted by 1/|X - c_i|^2
//    so the residual becomes the sine of the angular error. Works at any
//    field angle (no pinhole normalisation, fine past 90 degrees).
// 2. Non-linear: RefinePoint() runs Levenberg-Marquardt on the reprojection
//    error in raw pixels over all views (the maximum-likelihood estimate
//    under Gaussian pixel noise) and returns the covariance
//    (sum_i J_i^T J_i / sigma_i^2)^-1, J_i = d pixel_i / d point, and the
//    reprojection RMS.
// TriangulatePoint() does both from pixels.
//
// Failures (parallel rays, a point behind a camera or out of a model's valid
// region, a singular information matrix) return std::nullopt.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "engine/camera/camera.h"
#include "engine/camera/rigid.h"

namespace skywatch {

// One view of the point: the camera (not owned, must outlive the call), its
// pose and the observed raw pixel with its noise (standard deviation per
// axis, pixels).
struct PixelObservation {
  const Camera* camera = nullptr;
  Rigid3d world_from_cam;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double sigma_px = 0.5;
};

struct TriangulationOptions {
  int max_iterations = 30;
  // Stop when the step is below this fraction of the distance to the
  // nearest camera.
  double relative_step_tolerance = 1e-9;
  // Linear solution: smallest allowed angle between two of the rays
  // (radians); below it the depth is unobservable.
  double min_ray_angle = 1e-4;
  void Check() const;  // throws std::invalid_argument naming the field
};

struct TriangulatedPoint {
  Eigen::Vector3d position_in_world = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // m^2
  // sqrt(mean over views of |residual|^2), pixels.
  double reproj_rms_px = 0.0;
  // sum over views of |residual|^2 / sigma^2: chi-square with 2n - 3 dof
  // for a correct association.
  double chi2 = 0.0;
  std::vector<Eigen::Vector2d> residuals_px;  // projection - observation
  // Per view, the degrees of freedom its residual keeps: 2 - tr(H_ii), H the
  // hat matrix J C J^T / sigma^2 of the view's 2 rows (they add up to
  // 2n - 3), so E|residual_i|^2 = residual_dof_i sigma_i^2 (the pixel-noise
  // estimate, engine/localization/pixel_noise_estimator.h).
  std::vector<double> residual_dof;
  int num_iterations = 0;
};

// Linear triangulation from >= 2 rays (world frame; bearings need not be
// unit). nullopt if the rays are (nearly) parallel or the point lies behind
// one of the centres.
std::optional<Eigen::Vector3d> TriangulateBearings(
    const std::vector<Eigen::Vector3d>& centers_in_world,
    const std::vector<Eigen::Vector3d>& bearings_in_world,
    const TriangulationOptions& options = TriangulationOptions());

// Levenberg-Marquardt refinement from `initial`; >= 2 views.
std::optional<TriangulatedPoint> RefinePoint(
    const std::vector<PixelObservation>& views, const Eigen::Vector3d& initial,
    const TriangulationOptions& options = TriangulationOptions());

// Unprojects each pixel, triangulates linearly, refines.
std::optional<TriangulatedPoint> TriangulatePoint(
    const std::vector<PixelObservation>& views,
    const TriangulationOptions& options = TriangulationOptions());

// Wilson-Hilferty approximation of the chi-square quantile: the value a
// chi-square variable with `dof` degrees of freedom stays below with
// probability `p` (relative error < 1 % for dof >= 1 and p in [0.9, 0.99999]).
double ChiSquareQuantile(double p, int dof);

}  // namespace skywatch
