#pragma once
// Kinematic Kalman filter for one target in the world frame: constant
// velocity (state p, v) or constant acceleration (p, v, a). The state is
// always stored as 9 numbers; with the constant-velocity model the
// acceleration block stays exactly zero (no variance, no coupling), so one
// code path serves both models.
#include <Eigen/Core>
#include <vector>

namespace skywatch {

enum class MotionModel {
  kConstantVelocity,      // white-noise acceleration, PSD in m^2/s^3
  kConstantAcceleration,  // white-noise jerk, PSD in m^2/s^5
};

using StateVector = Eigen::Matrix<double, 9, 1>;
using StateCovariance = Eigen::Matrix<double, 9, 9>;

struct KinematicState {
  StateVector x = StateVector::Zero();          // [p, v, a], world frame, SI
  StateCovariance P = StateCovariance::Zero();  // of x

  Eigen::Vector3d Position() const { return x.head<3>(); }
  Eigen::Vector3d Velocity() const { return x.segment<3>(3); }
  Eigen::Vector3d Acceleration() const { return x.tail<3>(); }
  Eigen::Matrix3d PositionCovariance() const { return P.topLeftCorner<3, 3>(); }
  Eigen::Matrix3d VelocityCovariance() const { return P.block<3, 3>(3, 3); }
};

// State started at one measured position with a diffuse velocity (and, for
// the CA model, acceleration) prior: per-axis standard deviations.
KinematicState InitialState(MotionModel model, const Eigen::Vector3d& position,
                            const Eigen::Matrix3d& position_covariance, double velocity_sigma,
                            double acceleration_sigma);

// Propagates `state` by dt >= 0 seconds. noise_psd is the spectral density of
// the white acceleration (CV) or jerk (CA) per axis. With
// `with_process_noise` false only the deterministic part F P F^T is applied
// (what the prior uncertainty alone allows, used by the kinematic bounds).
KinematicState PredictState(MotionModel model, const KinematicState& state, double dt,
                            double noise_psd, bool with_process_noise = true);

// Per-axis position variance the process noise adds over dt.
double ProcessNoisePositionVariance(MotionModel model, double dt, double noise_psd);

// Position innovation of a measured point z with covariance R against a
// (predicted) state.
struct Innovation {
  Eigen::Vector3d residual = Eigen::Vector3d::Zero();  // z - H x
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();     // H P H^T + R
  Eigen::Matrix3d S_inv = Eigen::Matrix3d::Identity();
  double mahalanobis2 = 0.0;  // residual^T S^-1 residual (chi-square, 3 dof)
  double log_det_S = 0.0;
  bool valid = false;  // S positive definite
};
Innovation ComputeInnovation(const KinematicState& predicted, const Eigen::Vector3d& z,
                             const Eigen::Matrix3d& R);

// Kalman update with a position measurement (H = [I 0 0]); returns the
// posterior. `innovation` must come from ComputeInnovation on `predicted`.
KinematicState UpdateState(const KinematicState& predicted, const Innovation& innovation);

// Innovation of a single-view measurement: a unit bearing `direction`
// (world frame) seen from `origin` (the camera centre), with `covariance`
// (rad^2, world frame, of the unit vector; rank 2), against the predicted
// position. 2 dof: the gnomonic coordinates of the observed bearing in an
// orthonormal basis E of the plane perpendicular to the predicted bearing b,
// so h(p) = 0 at the prediction and H = E^T / range on the position (no
// information along the ray). docs/tracking.md, "Single-view
// (bearing-only) updates".
struct BearingInnovation {
  Eigen::Vector2d residual = Eigen::Vector2d::Zero();                   // rad (tangent)
  Eigen::Matrix<double, 2, 3> H = Eigen::Matrix<double, 2, 3>::Zero();  // d residual / d position
  Eigen::Matrix2d S = Eigen::Matrix2d::Identity();                      // H P H^T + E^T C E
  Eigen::Matrix2d S_inv = Eigen::Matrix2d::Identity();
  double mahalanobis2 = 0.0;  // chi-square, 2 dof
  double log_det_S = 0.0;
  double range_m = 0.0;            // predicted distance from the origin
  double along_ray_sigma_m = 0.0;  // predicted position sigma along the ray
  bool valid = false;              // in front of the camera (< 90 deg), S positive definite
};
BearingInnovation ComputeBearingInnovation(const KinematicState& predicted,
                                           const Eigen::Vector3d& origin,
                                           const Eigen::Vector3d& direction,
                                           const Eigen::Matrix3d& covariance);

// Extended Kalman update with a bearing (`innovation` from
// ComputeBearingInnovation on `predicted`).
KinematicState UpdateState(const KinematicState& predicted, const BearingInnovation& innovation);

// A group of states moved as one by a bearing of their common centre
// (near-collisions, docs/tracking.md): `innovation` from
// ComputeBearingInnovation on `group` (their mean state and covariance).
// Each state gets the group's gain K = P_g H^T S^-1 and so the same
// correction K r, and its covariance the Joseph form of that gain, (I - K
// H) P (I - K H)^T + K R K^T with R = S - H P_g H^T: positive
// semi-definite for any state, and their differences (the group's relative
// positions and velocities) unchanged.
void UpdateGroup(const KinematicState& group, const BearingInnovation& innovation,
                 std::vector<KinematicState*> states);

}  // namespace skywatch
