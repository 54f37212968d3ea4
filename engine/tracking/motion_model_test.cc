#include "engine/tracking/motion_model.h"

#include <gtest/gtest.h>

#include <random>

namespace skywatch {
namespace {

TEST(MotionModel, ConstantVelocityPredictionMatchesClosedForm) {
  KinematicState s = InitialState(MotionModel::kConstantVelocity, Eigen::Vector3d(1, 2, 3),
                                  Eigen::Matrix3d::Identity() * 0.25, 2.0, 0.0);
  s.x.segment<3>(3) = Eigen::Vector3d(4, -1, 0.5);
  const double dt = 0.5, q = 3.0;
  const KinematicState p = PredictState(MotionModel::kConstantVelocity, s, dt, q);
  EXPECT_TRUE(p.Position().isApprox(Eigen::Vector3d(3, 1.5, 3.25)));
  EXPECT_TRUE(p.Velocity().isApprox(s.Velocity()));
  // Per axis: var_p = 0.25 + dt^2 * 4 + q dt^3 / 3, cov_pv = dt * 4 + q dt^2 / 2.
  EXPECT_NEAR(p.P(0, 0), 0.25 + dt * dt * 4 + q * dt * dt * dt / 3, 1e-12);
  EXPECT_NEAR(p.P(0, 3), dt * 4 + q * dt * dt / 2, 1e-12);
  EXPECT_NEAR(p.P(3, 3), 4 + q * dt, 1e-12);
  EXPECT_NEAR(p.P(0, 1), 0.0, 1e-15);
  // No acceleration state in the CV model.
  EXPECT_EQ((p.P.block<3, 3>(6, 6).norm()), 0.0);
  EXPECT_EQ(p.Acceleration().norm(), 0.0);
  // Without process noise only F P F^T.
  const KinematicState d = PredictState(MotionModel::kConstantVelocity, s, dt, q, false);
  EXPECT_NEAR(d.P(0, 0), 0.25 + dt * dt * 4, 1e-12);
}

TEST(MotionModel, ConstantAccelerationPredictsParabola) {
  KinematicState s = InitialState(MotionModel::kConstantAcceleration, Eigen::Vector3d::Zero(),
                                  Eigen::Matrix3d::Identity(), 1.0, 1.0);
  s.x.segment<3>(3) = Eigen::Vector3d(1, 0, 0);
  s.x.tail<3>() = Eigen::Vector3d(0, 2, 0);
  const KinematicState p = PredictState(MotionModel::kConstantAcceleration, s, 2.0, 1.0);
  EXPECT_TRUE(p.Position().isApprox(Eigen::Vector3d(2, 4, 0)));
  EXPECT_TRUE(p.Velocity().isApprox(Eigen::Vector3d(1, 4, 0)));
  EXPECT_GT(p.P(6, 6), s.P(6, 6));  // jerk noise grows the acceleration variance
}

TEST(MotionModel, BlockPredictionEqualsDenseFPFt) {
  // The structured prediction against F P F^T + Q with dense 9x9 matrices.
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix<double, 9, 9> L;
  for (int i = 0; i < 81; ++i) L.data()[i] = n(rng);
  KinematicState s;
  s.P = L * L.transpose();
  for (int i = 0; i < 9; ++i) s.x[i] = n(rng);
  const double dt = 0.7, q = 2.5;
  Eigen::Matrix3d f, qb;
  f << 1, dt, dt * dt / 2, 0, 1, dt, 0, 0, 1;
  qb << std::pow(dt, 5) / 20, std::pow(dt, 4) / 8, std::pow(dt, 3) / 6,  //
      std::pow(dt, 4) / 8, std::pow(dt, 3) / 3, dt * dt / 2,             //
      std::pow(dt, 3) / 6, dt * dt / 2, dt;
  Eigen::Matrix<double, 9, 9> F, Q;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      F.block<3, 3>(3 * r, 3 * c) = f(r, c) * Eigen::Matrix3d::Identity();
      Q.block<3, 3>(3 * r, 3 * c) = q * qb(r, c) * Eigen::Matrix3d::Identity();
    }
  const KinematicState p = PredictState(MotionModel::kConstantAcceleration, s, dt, q);
  EXPECT_TRUE(p.x.isApprox(F * s.x, 1e-12));
  EXPECT_TRUE(p.P.isApprox(F * s.P * F.transpose() + Q, 1e-12));
  EXPECT_NEAR(ProcessNoisePositionVariance(MotionModel::kConstantAcceleration, dt, q), Q(0, 0),
              1e-12);
}

TEST(MotionModel, InnovationIsChiSquareAndUpdateShrinksCovariance) {
  KinematicState s = InitialState(MotionModel::kConstantVelocity, Eigen::Vector3d::Zero(),
                                  Eigen::Matrix3d::Identity(), 1.0, 0.0);
  const Eigen::Matrix3d R = Eigen::Vector3d(1.0, 1.0, 2.0).asDiagonal();
  const Innovation in = ComputeInnovation(s, Eigen::Vector3d(0, 0, 3), R);
  ASSERT_TRUE(in.valid);
  EXPECT_NEAR(in.mahalanobis2, 9.0 / 3.0, 1e-12);  // S_zz = 1 + 2
  EXPECT_NEAR(in.log_det_S, std::log(2.0 * 2.0 * 3.0), 1e-12);
  const KinematicState u = UpdateState(s, in);
  EXPECT_NEAR(u.Position().z(), 3.0 * 1.0 / 3.0, 1e-12);  // gain P / S
  EXPECT_NEAR(u.P(2, 2), 1.0 - 1.0 / 3.0, 1e-12);
  EXPECT_LT(u.PositionCovariance().trace(), s.PositionCovariance().trace());
  // A singular S is reported invalid.
  KinematicState zero;
  EXPECT_FALSE(ComputeInnovation(zero, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()).valid);
}

TEST(MotionModel, FilterConvergesOnNoisyStraightFlight) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.3);
  const Eigen::Vector3d v(6.0, -2.0, 1.0);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 0.09;
  KinematicState s =
      InitialState(MotionModel::kConstantVelocity, Eigen::Vector3d::Zero(), R, 15.0, 0.0);
  const double dt = 1.0 / 30.0;
  double sum_sq_filtered = 0.0, sum_sq_raw = 0.0;
  int count = 0;
  for (int k = 1; k <= 300; ++k) {
    const Eigen::Vector3d truth = v * k * dt;
    const Eigen::Vector3d z = truth + Eigen::Vector3d(n(rng), n(rng), n(rng));
    s = PredictState(MotionModel::kConstantVelocity, s, dt, 1.0);
    s = UpdateState(s, ComputeInnovation(s, z, R));
    if (k > 60) {
      sum_sq_filtered += (s.Position() - truth).squaredNorm();
      sum_sq_raw += (z - truth).squaredNorm();
      ++count;
    }
  }
  EXPECT_LT((s.Velocity() - v).norm(), 0.6);
  EXPECT_LT(std::sqrt(sum_sq_filtered / count), 0.5 * std::sqrt(sum_sq_raw / count));
}

}  // namespace
}  // namespace skywatch
