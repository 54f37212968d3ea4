#pragma once
// Two-view consistency of unit bearings (world frame), for association.
//
// For rays (c_a, b_a) and (c_b, b_b) with baseline t = c_b - c_a, the
// triple product e = b_a . (b_b x t) is zero when the rays meet. Its angular
// forms: b_b lies at asin(|e| / |t x b_a|) from the epipolar plane of b_a,
// and b_a at asin(|e| / |t x b_b|) from that of b_b; the symmetric angular
// error is the sum. For gating, e is normalised by its first-order variance
// from each bearing's covariance (a Sampson-like error): chi2 = e^2 / var(e),
// chi-square with 1 dof for a correct pair.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "engine/camera/camera.h"

namespace skywatch {

// Covariance (3x3, rank 2, in the camera frame) of the unit bearing of a
// pixel observed with isotropic noise sigma_px, from the model's Jacobian at
// the bearing. nullopt where the model has no (regular) Jacobian.
std::optional<Eigen::Matrix3d> BearingCovariance(const Camera& camera,
                                                 const Eigen::Vector3d& bearing_in_cam,
                                                 double sigma_px);

struct EpipolarError {
  double angle_a = 0.0;    // b_a to the epipolar plane of b_b, radians
  double angle_b = 0.0;    // b_b to the epipolar plane of b_a, radians
  double symmetric = 0.0;  // angle_a + angle_b
  double chi2 = 0.0;       // e^2 / var(e); infinite if var(e) is 0
  // Ray parameters of the closest points (c + depth * b); both positive
  // when the rays meet in front of both cameras.
  double depth_a = 0.0, depth_b = 0.0;
  bool InFront() const { return depth_a > 0 && depth_b > 0; }
};

// Bearings must be unit vectors in the world frame; covariances are the
// world-frame bearing covariances (R * BearingCovariance * R^T).
EpipolarError AngularEpipolarError(const Eigen::Vector3d& center_a,
                                   const Eigen::Vector3d& bearing_a, const Eigen::Matrix3d& cov_a,
                                   const Eigen::Vector3d& center_b,
                                   const Eigen::Vector3d& bearing_b, const Eigen::Matrix3d& cov_b);

// AngularEpipolarError's chi2 alone, bit for bit (no angles, no depths):
// the cheap first test of a pair gate, where most pairs fail (the
// localiser tests every candidate pair of every camera pair).
double EpipolarChi2(const Eigen::Vector3d& center_a, const Eigen::Vector3d& bearing_a,
                    const Eigen::Matrix3d& cov_a, const Eigen::Vector3d& center_b,
                    const Eigen::Vector3d& bearing_b, const Eigen::Matrix3d& cov_b);

}  // namespace skywatch
