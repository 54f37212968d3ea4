#include "engine/tracking/motion_model.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace skywatch {

KinematicState InitialState(MotionModel model, const Eigen::Vector3d& position,
                            const Eigen::Matrix3d& position_covariance, double velocity_sigma,
                            double acceleration_sigma) {
  KinematicState s;
  s.x.head<3>() = position;
  s.P.topLeftCorner<3, 3>() = position_covariance;
  s.P.block<3, 3>(3, 3) = Eigen::Matrix3d::Identity() * (velocity_sigma * velocity_sigma);
  if (model == MotionModel::kConstantAcceleration)
    s.P.block<3, 3>(6, 6) = Eigen::Matrix3d::Identity() * (acceleration_sigma * acceleration_sigma);
  return s;
}

double ProcessNoisePositionVariance(MotionModel model, double dt, double noise_psd) {
  if (dt <= 0.0) return 0.0;
  const double dt3 = dt * dt * dt;
  return noise_psd *
         (model == MotionModel::kConstantAcceleration ? dt3 * dt * dt / 20.0 : dt3 / 3.0);
}

KinematicState PredictState(MotionModel model, const KinematicState& state, double dt,
                            double noise_psd, bool with_process_noise) {
  if (dt <= 0.0) return state;
  const bool ca = model == MotionModel::kConstantAcceleration;
  // Per-axis transition and noise (same on the three axes), applied to the
  // 3x3 blocks of the 9x9 state: F = f (x) I3, Q = q (x) I3.
  Eigen::Matrix3d f = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d q = Eigen::Matrix3d::Zero();
  const double dt2 = dt * dt, dt3 = dt2 * dt;
  f(0, 1) = dt;
  if (ca) {
    f(0, 2) = 0.5 * dt2;
    f(1, 2) = dt;
    const double dt4 = dt3 * dt, dt5 = dt4 * dt;
    q << dt5 / 20, dt4 / 8, dt3 / 6,  //
        dt4 / 8, dt3 / 3, dt2 / 2,    //
        dt3 / 6, dt2 / 2, dt;
  } else {
    q(0, 0) = dt3 / 3;
    q(0, 1) = q(1, 0) = dt2 / 2;
    q(1, 1) = dt;
  }
  q *= noise_psd;
  // F = f (x) I3 is sparse and block-structured: apply it block by block
  // (this runs for every track every frame).
  const int n = ca ? 3 : 2;  // kinematic orders in use
  KinematicState out;
  out.x.setZero();
  for (int r = 0; r < n; ++r)
    for (int c = r; c < n; ++c) out.x.segment<3>(3 * r) += f(r, c) * state.x.segment<3>(3 * c);
  StateCovariance A = StateCovariance::Zero();  // F P
  for (int r = 0; r < n; ++r)
    for (int c = r; c < n; ++c)
      A.block(3 * r, 0, 3, 3 * n) += f(r, c) * state.P.block(3 * c, 0, 3, 3 * n);
  out.P.setZero();  // (F P) F^T
  for (int r = 0; r < n; ++r)
    for (int c = r; c < n; ++c)
      out.P.block(0, 3 * r, 3 * n, 3) += f(r, c) * A.block(0, 3 * c, 3 * n, 3);
  if (with_process_noise)
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) out.P.block<3, 3>(3 * r, 3 * c).diagonal().array() += q(r, c);
  out.P = 0.5 * (out.P + out.P.transpose()).eval();
  return out;
}

namespace {

// S^-1, the chi-square and ln det S of an innovation (residual, S) of
// either kind; valid = false when S is not positive definite.
template <typename In>
void Finish(In* in) {
  const double det = in->S.determinant();
  if (!(det > 0.0) || !std::isfinite(det)) return;
  in->S_inv = in->S.inverse();
  in->mahalanobis2 = in->residual.dot(in->S_inv * in->residual);
  in->log_det_S = std::log(det);
  in->valid = std::isfinite(in->mahalanobis2) && in->mahalanobis2 >= 0.0;
}

// Kalman update given P H^T (9 x M), S^-1 and the residual.
template <int M>
KinematicState KalmanUpdate(const KinematicState& predicted, const Eigen::Matrix<double, 9, M>& PHt,
                            const Eigen::Matrix<double, M, M>& S_inv,
                            const Eigen::Matrix<double, M, 1>& residual) {
  const Eigen::Matrix<double, 9, M> K = PHt * S_inv;
  KinematicState out;
  out.x = predicted.x + K * residual;
  out.P = predicted.P - K * PHt.transpose();
  out.P = 0.5 * (out.P + out.P.transpose()).eval();
  return out;
}

}  // namespace

Innovation ComputeInnovation(const KinematicState& predicted, const Eigen::Vector3d& z,
                             const Eigen::Matrix3d& R) {
  Innovation in;
  in.residual = z - predicted.x.head<3>();
  in.S = predicted.P.topLeftCorner<3, 3>() + R;
  Finish(&in);
  return in;
}

KinematicState UpdateState(const KinematicState& predicted, const Innovation& innovation) {
  // K = P H^T S^-1 with H = [I 0 0]: P H^T is the first three columns of P.
  const Eigen::Matrix<double, 9, 3> PHt = predicted.P.leftCols<3>();
  return KalmanUpdate<3>(predicted, PHt, innovation.S_inv, innovation.residual);
}

BearingInnovation ComputeBearingInnovation(const KinematicState& predicted,
                                           const Eigen::Vector3d& origin,
                                           const Eigen::Vector3d& direction,
                                           const Eigen::Matrix3d& covariance) {
  BearingInnovation in;
  const Eigen::Vector3d d = predicted.x.head<3>() - origin;
  const double range = d.norm();
  if (!(range > 0.0) || !std::isfinite(range)) return in;
  const Eigen::Vector3d b = d / range;
  const double c = b.dot(direction);
  if (!(c > 0.0)) return in;  // behind the camera
  const Eigen::Vector3d helper =
      std::abs(b.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Matrix<double, 3, 2> E;
  E.col(0) = b.cross(helper).normalized();
  E.col(1) = b.cross(E.col(0));
  in.range_m = range;
  in.residual = E.transpose() * direction / c;
  in.H = E.transpose() / range;
  const Eigen::Matrix3d P = predicted.P.topLeftCorner<3, 3>();
  in.along_ray_sigma_m = std::sqrt(std::max(0.0, b.dot(P * b)));
  in.S = in.H * P * in.H.transpose() + E.transpose() * covariance * E;
  in.S = 0.5 * (in.S + in.S.transpose()).eval();
  Finish(&in);
  return in;
}

KinematicState UpdateState(const KinematicState& predicted, const BearingInnovation& innovation) {
  // H_full = [H 0 0]: P H_full^T = P.leftCols<3>() H^T.
  const Eigen::Matrix<double, 9, 2> PHt = predicted.P.leftCols<3>() * innovation.H.transpose();
  return KalmanUpdate<2>(predicted, PHt, innovation.S_inv, innovation.residual);
}

void UpdateGroup(const KinematicState& group, const BearingInnovation& innovation,
                 std::vector<KinematicState*> states) {
  const Eigen::Matrix<double, 9, 2> PHt = group.P.leftCols<3>() * innovation.H.transpose();
  const Eigen::Matrix<double, 9, 2> K = PHt * innovation.S_inv;
  const Eigen::Matrix2d R =
      innovation.S - innovation.H * group.P.topLeftCorner<3, 3>() * innovation.H.transpose();
  Eigen::Matrix<double, 2, 9> H = Eigen::Matrix<double, 2, 9>::Zero();
  H.leftCols<3>() = innovation.H;
  const StateCovariance A = StateCovariance::Identity() - K * H;
  const StateVector dx = K * innovation.residual;
  for (KinematicState* s : states) {
    s->x += dx;
    s->P = A * s->P * A.transpose() + K * R * K.transpose();
    s->P = 0.5 * (s->P + s->P.transpose()).eval();
  }
}

}  // namespace skywatch
