#include "engine/tracking/motion_model.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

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

// A near-collision's shared blob (docs/tracking.md "Near-collisions: merged
// blobs shared"): two tracks 1 m apart at 35 m, one just updated by a point
// (0.05 m sigma), the other coasting (0.5 m), one bearing of their centre
// 0.3 m off (0.35 m sigma). UpdateGroup moves both by the same correction (their relative
// position and velocity unchanged) and keeps their covariances positive
// definite; each track's own update (UpdateState with its own
// gain) moves the coasting one over 10 times more and changes the pair.
TEST(MotionModel, GroupUpdateMovesTheGroupNotItsMembersApart) {
  KinematicState a = InitialState(MotionModel::kConstantVelocity, Eigen::Vector3d(-0.5, 0, 35),
                                  Eigen::Matrix3d::Identity() * 0.05 * 0.05, 0.2, 0.0);
  KinematicState b = InitialState(MotionModel::kConstantVelocity, Eigen::Vector3d(0.5, 0, 35),
                                  Eigen::Matrix3d::Identity() * 0.5 * 0.5, 1.0, 0.0);
  a.x.segment<3>(3) = Eigen::Vector3d(8, 0, 0);
  b.x.segment<3>(3) = Eigen::Vector3d(8, 0.8, 0);
  KinematicState group;
  group.x = 0.5 * (a.x + b.x);
  group.P = 0.5 * (a.P + b.P);
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  const Eigen::Vector3d blob = (group.Position() + Eigen::Vector3d(0.3, 0, 0)).normalized();
  const Eigen::Matrix3d noise = Eigen::Matrix3d::Identity() * 1e-4;  // 0.35 m at 35 m
  const BearingInnovation in = ComputeBearingInnovation(group, origin, blob, noise);
  ASSERT_TRUE(in.valid);
  KinematicState ga = a, gb = b;
  UpdateGroup(group, in, {&ga, &gb});
  EXPECT_TRUE((gb.x - ga.x).isApprox(b.x - a.x, 1e-9));
  EXPECT_GT((ga.Position() - a.Position()).x(), 0.1);  // the group moved towards the blob
  for (const KinematicState* s : {&ga, &gb}) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(
        s->P.topLeftCorner<6, 6>());
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  }
  const auto position_var = [](const KinematicState& s) { return s.PositionCovariance().trace(); };
  // The coasting one is better known; the other carries the common
  // correction's noise (K R K^T, measured 0.0075 -> 0.067 m^2): it moved
  // with the group.
  EXPECT_LT(position_var(gb), position_var(b));
  EXPECT_GT(position_var(ga), position_var(a));
  EXPECT_LT(position_var(ga), position_var(gb));
  // Each with its own gain (the blob shifted by each one's offset from the
  // centre, as before): the pair's relative position changes.
  const Eigen::Vector3d centre = group.Position().normalized();
  auto own = [&](const KinematicState& s) {
    const Eigen::Vector3d shifted = (blob + s.Position().normalized() - centre).normalized();
    return UpdateState(s, ComputeBearingInnovation(s, origin, shifted, noise));
  };
  const KinematicState oa = own(a), ob = own(b);
  const double moved_a = (oa.Position() - a.Position()).norm();
  const double moved_b = (ob.Position() - b.Position()).norm();
  EXPECT_GT(moved_b, 10 * moved_a);
  EXPECT_GT(((ob.Position() - oa.Position()) - (b.Position() - a.Position())).norm(), 0.1);
}

}  // namespace
}  // namespace skywatch
